# ftasim_tools (scenario files, outputs, command verbs) and the ftasim executable.
# The renderer's libraries (tools/render/: frame output, and the renderer).
add_subdirectory(render)

add_library(ftasim_tools STATIC
  scenario/yaml_reader.cpp
  scenario/yaml_text.cpp
  scenario/scenario_loader.cpp
  scenario/scenario_writer.cpp
  scenario/scenario_digest.cpp
  scenario/rotor_commands_csv.cpp
  plan/scenario_plan.cpp
  cli/plan_command.cpp
  output/output_folder.cpp
  cli/interrupt.cpp
  cli/run_progress.cpp
  cli/analyze_command.cpp
  cli/run_command.cpp
  cli/run_profile.cpp
  cli/thread_count.cpp
  cli/replay_command.cpp
  cli/render_command.cpp
  bench/bench_command.cpp
  bench/hover_bench.cpp
  bench/mujoco_scene.cpp
  bench/render_bench.cpp
  bench/faults_bench.cpp
  bench/loads_bench.cpp
  batch/batch_sampling.cpp
  batch/batch_statistics.cpp
  batch/key_path.cpp
  batch/success_expression.cpp
  batch/batch_file.cpp
  batch/batch_run.cpp
  batch/batch_flight.cpp
  batch/batch_runner.cpp
)
# profile.json names the version and build type of the binary that timed the run.
set_source_files_properties(cli/run_profile.cpp PROPERTIES COMPILE_DEFINITIONS
  "FTASIM_VERSION=\"${PROJECT_VERSION}\";FTASIM_BUILD_TYPE=\"$<CONFIG>\"")
target_link_libraries(ftasim_tools PUBLIC ftasim_engine ftasim_assembly ftasim_planning ftasim_render yaml-cpp CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# Boost.Math (header-only): the normal and beta quantiles of the batch statistics and sampling.
find_package(Boost 1.74 REQUIRED)
target_link_libraries(ftasim_tools PRIVATE Boost::headers)
# MuJoCo 2.2.2, the baseline of `ftasim bench`; its headers stay inside tools/bench/mujoco_scene.cpp
# (an imported target: they are system headers, so its warnings stay out of ours).
# Debian's config also names /usr/include/libqhull_r/ (from libqhull-dev, which mujoco.h never
# includes and the package does not pull in): keep only the include folders that exist.
find_package(mujoco REQUIRED)
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing)
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
target_link_libraries(ftasim_tools PRIVATE mujoco::mujoco)

add_executable(ftasim main.cpp)
target_link_libraries(ftasim PRIVATE ftasim_tools)
set_target_properties(ftasim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Micro-benchmark of the control allocator (Google Benchmark).
find_package(benchmark REQUIRED)
add_executable(allocation_bench bench/allocation_bench.cpp)
target_link_libraries(allocation_bench PRIVATE ftasim_assembly benchmark::benchmark)
# Micro-benchmark of the parallel stepper's fork-join (Google Benchmark).
add_executable(fork_join_bench bench/fork_join_bench.cpp)
target_link_libraries(fork_join_bench PRIVATE ftasim_engine benchmark::benchmark)
