# The cloth solver: Eigen only. Collision back ends plug in behind collider.h, each its own
# library: bullet/ (obstacles) and fcl/ (the triangle hierarchy of cloth-cloth contact).
add_library(largesteps_cloth
  src/adaptive_stepper.cpp
  src/aerodynamics.cpp
  src/aggregation.cpp
  src/bend_energy.cpp
  src/quadratic_bend_energy.cpp
  src/block_sparse_matrix.cpp
  src/cloth.cpp
  src/cloth_asset.cpp
  src/cloth_snapshot.cpp
  src/colour_order.cpp
  src/constraints.cpp
  src/body_response.cpp
  src/contact_response.cpp
  src/contact_stage.cpp
  src/continuous_collision.cpp
  src/filtered_pcg.cpp
  src/gauss_seidel.cpp
  src/force_model.cpp
  src/frame_budget.cpp
  src/implicit_euler.cpp
  src/integrator.cpp
  src/membrane_element.cpp
  src/multigrid_preconditioner.cpp
  src/parallel.cpp
  src/prefilter.cpp
  src/prefiltered_pcg.cpp
  src/proximity.cpp
  src/reference_solver.cpp
  src/row_pairs.cpp
  src/self_contact.cpp
  src/shear_energy.cpp
  src/solver_settings.cpp
  src/step_profile.cpp
  src/strain_limiter.cpp
  src/stretch_energy.cpp
  src/symmetric_block_matrix.cpp
  src/symplectic_euler.cpp
  src/triangle_mesh.cpp
)
add_library(largesteps::cloth ALIAS largesteps_cloth)
target_include_directories(largesteps_cloth PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# OpenMP for the row and element loops (parallel.h); g++ brings its runtime, libgomp.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(largesteps_cloth
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE largesteps_warnings largesteps_determinism)

add_subdirectory(bullet)
add_subdirectory(fcl)
