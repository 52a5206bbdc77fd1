# ftasim_tools (scenario files, outputs, command verbs) and the ftasim executable.
add_library(ftasim_tools STATIC
  scenario/yaml_reader.cpp
  scenario/scenario_loader.cpp
  scenario/scenario_writer.cpp
  scenario/rotor_commands_csv.cpp
  output/atomic_file.cpp
  cli/analyze_command.cpp
  cli/run_command.cpp
  cli/replay_command.cpp
  bench/bench_command.cpp
  bench/hover_bench.cpp
  bench/mujoco_scene.cpp
)
target_link_libraries(ftasim_tools PUBLIC ftasim_engine ftasim_assembly yaml-cpp CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# MuJoCo 2.2.2, the baseline of `ftasim bench`; its headers stay inside tools/bench/mujoco_scene.cpp
# (an imported target: they are system headers, so its warnings stay out of ours).
find_package(mujoco REQUIRED)
target_link_libraries(ftasim_tools PRIVATE mujoco::mujoco)

add_executable(ftasim main.cpp)
target_link_libraries(ftasim PRIVATE ftasim_tools)
set_target_properties(ftasim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Micro-benchmark of the control allocator (Google Benchmark).
find_package(benchmark REQUIRED)
add_executable(allocation_bench bench/allocation_bench.cpp)
target_link_libraries(allocation_bench PRIVATE ftasim_assembly benchmark::benchmark)
