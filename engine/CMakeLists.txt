# ftasim_engine: how an assembly moves: Bullet world, rotor and motor models, control, recording.
add_library(ftasim_engine STATIC
  replay_file.cpp
  staged_file.cpp
  temporary_file.cpp
  input_file.cpp
  printable_text.cpp
  rotor_bank.cpp
  drag.cpp
  body_model.cpp
  docking.cpp
  physics_world.cpp
  initial_contacts.cpp
  slot_pull_constraint.cpp
  merge.cpp
  pid_controller.cpp
  lqr_controller.cpp
  linearize.cpp
  body_runtime.cpp
  simulation.cpp
  recorder.cpp
)
target_link_libraries(ftasim_engine PUBLIC ftasim_assembly PkgConfig::BULLET TBB::tbb PRIVATE fmt::fmt)
# The replay file: JSON in its header and events, zlib's crc32 for its checksums.
find_package(ZLIB REQUIRED)
target_link_libraries(ftasim_engine PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB)
