# ftasim_planning: what the planner decides (assignment, schedule, paths) on assembly/ and OMPL; no Bullet, TBB or EGL.
add_library(ftasim_planning STATIC
  assignment.cpp
)
target_link_libraries(ftasim_planning PUBLIC Eigen3::Eigen)
