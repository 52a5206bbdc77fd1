# ftasim_assembly: what an assembly is and can do; pure math on Eigen and COIN-OR Clp (no Bullet, OMPL, TBB or EGL).
add_library(ftasim_assembly STATIC
  tetrahedron.cpp
  module_geometry.cpp
  module_parts.cpp
  mass_properties.cpp
  fractal.cpp
  docking_pair.cpp
  flight_spline.cpp
  assembly_mass.cpp
  rotor_set.cpp
  disks.cpp
  truss.cpp
  truss_solve.cpp
  truss_loads.cpp
  tetra3d.cpp
  port_loads.cpp
  body_truss.cpp
  allocation.cpp
  linearization.cpp
  hover_feasibility.cpp
  control_margin.cpp
  hover_points.cpp
  zonotope_normals.cpp
  fatal_failures.cpp
)
target_link_libraries(ftasim_assembly PUBLIC Eigen3::Eigen PRIVATE fmt::fmt PkgConfig::CLP)
