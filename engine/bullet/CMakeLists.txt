# ftasim_bullet: the Bullet adapter, the one target whose sources see Bullet's headers.
# Its public header (physics_world.h) is Bullet-free: the engine steps, reads and pulls bodies
# through it in Eigen types, so Bullet's include folders stay PRIVATE here and no other engine
# source can include a Bullet header by accident (tests/include_boundaries_test.py checks the
# includes themselves). Of the engine it includes only the plain data headers (body_model.h,
# body_state.h, slot_pull.h, rotation_vector.h, scenario.h) and calls nothing that ftasim_engine
# defines, so the engine links it without a cycle.
add_library(ftasim_bullet STATIC
  physics_world.cpp
  physics_world_shards.cpp
  shard_layout.cpp
  slot_pull_constraint.cpp
)
target_link_libraries(ftasim_bullet PUBLIC ftasim_assembly Eigen3::Eigen PRIVATE PkgConfig::BULLET)
