# The engine: frame loop, scenes and output. Depends on cloth/, never the other way.
add_library(largesteps_engine
  src/cloth_component.cpp
  src/frame_loop.cpp
  src/frame_output.cpp
  src/run_statistics.cpp
)
add_library(largesteps::engine ALIAS largesteps_engine)
target_include_directories(largesteps_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(largesteps_engine
  PUBLIC largesteps::cloth
  PRIVATE largesteps_warnings)
