# The engine: frame loop, the Bullet world, scenes and output. Depends on cloth/ and its
# collision back ends, never the other way.
add_library(largesteps_engine
  src/body_attachments.cpp
  src/cloth_component.cpp
  src/frame_loop.cpp
  src/frame_output.cpp
  src/physics_world.cpp
  src/run_statistics.cpp
)
add_library(largesteps::engine ALIAS largesteps_engine)
target_include_directories(largesteps_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(largesteps_engine
  PUBLIC largesteps::cloth largesteps::cloth_bullet largesteps::cloth_fcl
  PRIVATE largesteps_warnings)
