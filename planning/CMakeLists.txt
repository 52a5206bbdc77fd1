# ftasim_planning: what the planner decides (assignment, schedule, paths) on assembly/ and OMPL; no Bullet, TBB or EGL.
add_library(ftasim_planning STATIC
  assignment.cpp
  fault_aware_assignment.cpp
)
target_link_libraries(ftasim_planning PUBLIC ftasim_assembly Eigen3::Eigen)
