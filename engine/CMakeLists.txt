# ftasim_replay: a leaf with no physics: the replay file format and the file handling every reader
# and writer of ftasim shares (regular-file input, owned temporaries and their one atomic commit,
# staged outputs, printable text). The renderer links it, not the engine, and so never links Bullet.
# The replay file: JSON in its header and events, zlib's crc32 for its checksums.
find_package(ZLIB REQUIRED)
add_library(ftasim_replay STATIC
  replay_file.cpp
  atomic_output.cpp
  staged_file.cpp
  temporary_file.cpp
  input_file.cpp
  printable_text.cpp
)
target_link_libraries(ftasim_replay PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB PRIVATE fmt::fmt)

# The Bullet adapter (engine/bullet/: ftasim_bullet), which the engine links.
add_subdirectory(bullet)

# ftasim_engine: how an assembly moves: rotor and motor models, control, docking, recording, with
# Bullet as the integrator behind the adapter (no Bullet include folder for these sources).
add_library(ftasim_engine STATIC
  rotor_bank.cpp
  drag.cpp
  body_model.cpp
  docking.cpp
  initial_contacts.cpp
  merge.cpp
  pid_controller.cpp
  lqr_controller.cpp
  linearize.cpp
  body_runtime.cpp
  event_json.cpp
  step_executor.cpp
  simulation.cpp
  state_file.cpp
  latch_loads.cpp
  recorder.cpp
)
target_link_libraries(ftasim_engine PUBLIC ftasim_replay ftasim_assembly ftasim_bullet TBB::tbb PRIVATE fmt::fmt)
