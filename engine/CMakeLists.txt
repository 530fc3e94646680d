# The engine: frame loop, the Bullet world, scenes and output. Depends on cloth/ and its
# collision back ends, never the other way.
add_library(largesteps_engine
  src/body_attachments.cpp
  src/cloth_component.cpp
  src/contact_manifolds.cpp
  src/frame_loop.cpp
  src/frame_output.cpp
  src/physics_world.cpp
  src/run_statistics.cpp
  src/scene_snapshot.cpp
  src/snapshot_file.cpp
)
add_library(largesteps::engine ALIAS largesteps_engine)
target_include_directories(largesteps_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(largesteps_engine
  PUBLIC largesteps::cloth largesteps::cloth_bullet largesteps::cloth_fcl
  PRIVATE largesteps_warnings)

# The headless renderer (render/osmesa_renderer.h): OSMesa (Mesa's off-screen OpenGL) through
# pkg-config, its GL entry points looked up at run time, and libpng for the frames. Both are
# imported targets, so their headers come in as SYSTEM.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
add_library(largesteps_render
  src/render/camera.cpp
  src/render/image.cpp
  src/render/osmesa_renderer.cpp
  src/render/render_scene.cpp
  src/render/shape_meshes.cpp
  src/render/video.cpp
)
add_library(largesteps::render ALIAS largesteps_render)
target_link_libraries(largesteps_render
  PUBLIC largesteps::engine
  PRIVATE PkgConfig::OSMESA PNG::PNG largesteps_warnings largesteps_determinism)

# Scene files (scene_file.h, docs/scene_format.md): JSON read with nlohmann-json, OBJ meshes with
# tinyobjloader (Debian's double-precision build, whose target defines TINYOBJLOADER_USE_DOUBLE),
# and the builder of engine::Scene from a SceneDescription. Neither library shows in the public
# headers, so both are PRIVATE; their imported targets bring their headers in as SYSTEM.
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(tinyobjloader REQUIRED CONFIG)
add_library(largesteps_scene_files
  src/json_reader.cpp
  src/obj_mesh.cpp
  src/scene_builder.cpp
  src/scene_file.cpp
  src/scene_file_bodies.cpp
  src/scene_file_cloths.cpp
  src/scene_resolution.cpp
)
add_library(largesteps::scene_files ALIAS largesteps_scene_files)
target_link_libraries(largesteps_scene_files
  PUBLIC largesteps::engine
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader_double largesteps_warnings
          largesteps_determinism)
