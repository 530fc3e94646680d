# Scene builders shared by the command-line program, the tests and the benchmarks.
add_library(largesteps_scenes scenes/built_in_scenes.cpp scenes/contact_scenes.cpp)
add_library(largesteps::scenes ALIAS largesteps_scenes)
target_include_directories(largesteps_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(largesteps_scenes PUBLIC largesteps::engine PRIVATE largesteps_warnings)
