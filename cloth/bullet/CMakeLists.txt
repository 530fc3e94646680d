# Obstacles from a Bullet collision world (bullet_obstacles.h). Debian's BulletConfig.cmake is
# broken, so CMake's FindBullet module finds it (variables, no imported target).
find_package(Bullet REQUIRED)
add_library(largesteps_cloth_bullet
  src/bullet_obstacles.cpp
  src/face_points.cpp
  src/obstacles_impl.cpp
  src/particle_tree.cpp
  src/shape_distance.cpp
  src/swept_features.cpp
)
add_library(largesteps::cloth_bullet ALIAS largesteps_cloth_bullet)
target_include_directories(largesteps_cloth_bullet PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(largesteps_cloth_bullet SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
target_link_libraries(largesteps_cloth_bullet
  PUBLIC largesteps::cloth ${BULLET_LIBRARIES}
  PRIVATE largesteps_warnings largesteps_determinism)
