# ftasim_tools (scenario files, outputs, command verbs) and the ftasim executable.
add_library(ftasim_tools STATIC
  scenario/yaml_reader.cpp
  scenario/scenario_loader.cpp
  scenario/scenario_writer.cpp
  output/atomic_file.cpp
  cli/analyze_command.cpp
  cli/run_command.cpp
  cli/replay_command.cpp
)
target_link_libraries(ftasim_tools PUBLIC ftasim_engine ftasim_assembly yaml-cpp CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)

add_executable(ftasim main.cpp)
target_link_libraries(ftasim PRIVATE ftasim_tools)
set_target_properties(ftasim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
