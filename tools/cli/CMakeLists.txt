# The largesteps command-line program, built to build/bin/largesteps.
find_package(nlohmann_json 3 REQUIRED CONFIG)
add_executable(largesteps
  main.cpp
  arguments.cpp
  bench_command.cpp
  bench_measures.cpp
  budget_command.cpp
  contact_bench.cpp
  coupling_bench.cpp
  frame_rendering.cpp
  frame_time_chart.cpp
  kernel_bench.cpp
  profile_command.cpp
  progress_line.cpp
  scene_loading.cpp
  tolerance_command.cpp
  run_command.cpp
  scene_options.cpp
)
target_link_libraries(largesteps PRIVATE largesteps::scenes largesteps::scene_files largesteps::render
                      nlohmann_json::nlohmann_json
                      largesteps_warnings)
