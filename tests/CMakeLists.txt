find_package(Catch2 2 REQUIRED CONFIG)
include(Catch)

# One executable per area; every TEST_CASE becomes its own ctest test.
function(largesteps_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain largesteps_test_support
                        largesteps_warnings)
  # --warn NoTests: a test whose name ctest cannot pass back whole (a ";" splits it into a
  # CMake list) matches nothing and would pass without running; with it, it fails.
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} EXTRA_ARGS --warn NoTests)
endfunction()

add_library(largesteps_test_support INTERFACE)
target_include_directories(largesteps_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(largesteps_test_support INTERFACE largesteps::cloth)

largesteps_add_test(membrane_energy_test membrane_energy_test.cpp)
largesteps_add_test(membrane_element_test membrane_element_test.cpp)
largesteps_add_test(bend_energy_test bend_energy_test.cpp)
largesteps_add_test(quadratic_bend_energy_test quadratic_bend_energy_test.cpp)
largesteps_add_test(element_invariants_test element_invariants_test.cpp)
largesteps_add_test(aerodynamics_test aerodynamics_test.cpp)

# Scene-level tests build their scenes with the program's own builders.
add_library(largesteps_scene_test_support INTERFACE)
target_link_libraries(largesteps_scene_test_support INTERFACE largesteps::scenes)
function(largesteps_add_scene_test name)
  largesteps_add_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE largesteps_scene_test_support)
endfunction()
largesteps_add_test(mesh_test mesh_test.cpp)
largesteps_add_scene_test(hanging_sheet_test hanging_sheet_test.cpp)
largesteps_add_scene_test(stability_test stability_test.cpp)
largesteps_add_scene_test(adaptive_step_test adaptive_step_test.cpp)
largesteps_add_scene_test(free_fall_test free_fall_test.cpp)
largesteps_add_test(assembly_test assembly_test.cpp)
largesteps_add_test(block_matrix_test block_matrix_test.cpp)
largesteps_add_test(filtered_pcg_test filtered_pcg_test.cpp)
largesteps_add_scene_test(determinism_test determinism_test.cpp)
largesteps_add_scene_test(constraint_step_test constraint_step_test.cpp)
largesteps_add_scene_test(multigrid_test multigrid_test.cpp)
largesteps_add_test(gauss_seidel_test gauss_seidel_test.cpp)
largesteps_add_scene_test(prefiltered_pcg_test prefiltered_pcg_test.cpp)
largesteps_add_scene_test(allocation_test allocation_test.cpp)
largesteps_add_scene_test(strain_limiter_test strain_limiter_test.cpp)
largesteps_add_scene_test(frame_budget_test frame_budget_test.cpp)

if(TARGET largesteps)
  add_test(NAME command_line COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
           $<TARGET_FILE:largesteps>)
endif()

# Contact: the geometry and narrow phase (Eigen only), the back ends, the engine's world.
largesteps_add_test(geometry_test geometry_test.cpp)
largesteps_add_test(self_contact_test self_contact_test.cpp)
largesteps_add_test(triangle_hierarchy_test triangle_hierarchy_test.cpp)
target_link_libraries(triangle_hierarchy_test PRIVATE largesteps::cloth_fcl)
largesteps_add_test(bullet_obstacles_test bullet_obstacles_test.cpp)
target_link_libraries(bullet_obstacles_test PRIVATE largesteps::cloth_bullet)
largesteps_add_scene_test(physics_world_test physics_world_test.cpp)
largesteps_add_test(contact_stage_test contact_stage_test.cpp)
largesteps_add_test(body_response_test body_response_test.cpp)
largesteps_add_scene_test(contact_scenes_test contact_scenes_test.cpp)
largesteps_add_test(render_test render_test.cpp)
target_link_libraries(render_test PRIVATE largesteps::render)

# Scene files: loading, refusals, OBJ import, and scenes built from files against the built-in ones.
largesteps_add_scene_test(scene_file_test scene_file_test.cpp obj_mesh_test.cpp scene_builder_test.cpp)
target_link_libraries(scene_file_test PRIVATE largesteps::scene_files)
target_compile_definitions(scene_file_test PRIVATE LARGESTEPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The samples as a user runs them (samples/<name>/<name>.json), shortened.
largesteps_add_scene_test(samples_test samples_test.cpp)
target_link_libraries(samples_test PRIVATE largesteps::scene_files)
target_compile_definitions(samples_test PRIVATE LARGESTEPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Snapshots: runs saved, loaded into freshly built scenes and continued bit for bit; the file's checks.
largesteps_add_scene_test(snapshot_test snapshot_test.cpp snapshot_file_test.cpp)
target_link_libraries(snapshot_test PRIVATE largesteps::scene_files)
target_compile_definitions(snapshot_test PRIVATE LARGESTEPS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
