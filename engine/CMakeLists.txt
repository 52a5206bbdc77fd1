# ftasim_engine: how an assembly moves: Bullet world, rotor and motor models, control, recording.
add_library(ftasim_engine STATIC
  replay_file.cpp
)
target_link_libraries(ftasim_engine PUBLIC ftasim_assembly PkgConfig::BULLET TBB::tbb PRIVATE fmt::fmt)
