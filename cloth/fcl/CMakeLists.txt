# The bounding-volume hierarchy of a cloth's triangles over FCL (fcl_triangle_hierarchy.h).
# The config package, not pkg-config: fcl.pc forces -std=c++11 onto its users, while the imported
# target `fcl` carries only include directories and its link dependencies (ccd, Eigen3::Eigen,
# octomap), so our -std=c++20 and warning flags stay as they are (checked in build.ninja).
# Its headers come in as SYSTEM, as an imported target's include directories do.
find_package(fcl CONFIG REQUIRED)
add_library(largesteps_cloth_fcl
  src/fcl_triangle_hierarchy.cpp
)
add_library(largesteps::cloth_fcl ALIAS largesteps_cloth_fcl)
target_include_directories(largesteps_cloth_fcl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(largesteps_cloth_fcl
  PUBLIC largesteps::cloth
  PRIVATE fcl largesteps_warnings largesteps_determinism)
