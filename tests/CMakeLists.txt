find_package(Catch2 2 REQUIRED CONFIG)
include(Catch)

# One executable per area; every TEST_CASE becomes its own ctest test.
function(largesteps_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain largesteps_test_support
                        largesteps_warnings)
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()

add_library(largesteps_test_support INTERFACE)
target_include_directories(largesteps_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(largesteps_test_support INTERFACE largesteps::cloth)
