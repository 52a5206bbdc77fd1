# ftasim_planning: what the planner decides (assignment, schedule, paths) on assembly/ and OMPL; no Bullet, TBB or EGL.
add_library(ftasim_planning STATIC
  assignment.cpp
  fault_aware_assignment.cpp
  airspace.cpp
  transfer_timing.cpp
  transfer_planner.cpp
  assembly_plan.cpp
)
# OMPL's headers as system headers (they warn under -Wextra), its libraries through its config.
target_include_directories(ftasim_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(ftasim_planning PUBLIC ftasim_assembly Eigen3::Eigen PRIVATE fmt::fmt ${OMPL_LIBRARIES})
