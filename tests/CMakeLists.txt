# GoogleTest suites, mirroring the source tree: one executable per source folder, labelled by it.
include(GoogleTest)

add_executable(assembly_tests
  assembly/tetrahedron_test.cpp
  assembly/fractal_test.cpp
  assembly/module_geometry_test.cpp
  assembly/mass_properties_test.cpp
  assembly/module_parts_test.cpp
  assembly/assembly_mass_test.cpp
  assembly/rotor_set_test.cpp
  assembly/disks_test.cpp
  assembly/truss_test.cpp
  assembly/truss_solve_test.cpp
  assembly/truss_loads_test.cpp
  assembly/tetra3d_test.cpp
  assembly/port_loads_test.cpp
  assembly/body_truss_test.cpp
  assembly/allocation_test.cpp
  assembly/linearization_test.cpp
  assembly/hover_feasibility_test.cpp
  assembly/control_margin_test.cpp
  assembly/fatal_failures_test.cpp
  assembly/docking_pair_test.cpp
  assembly/flight_spline_test.cpp
)
target_link_libraries(assembly_tests PRIVATE ftasim_assembly GTest::gtest_main)
gtest_discover_tests(assembly_tests PROPERTIES LABELS "assembly" DISCOVERY_TIMEOUT 60)

add_executable(planning_tests
  planning/assignment_test.cpp
  planning/fault_aware_assignment_test.cpp
  planning/airspace_test.cpp
  planning/transfer_timing_test.cpp
  planning/transfer_planner_test.cpp
  planning/assembly_plan_test.cpp
)
target_link_libraries(planning_tests PRIVATE ftasim_planning GTest::gtest_main)
gtest_discover_tests(planning_tests PROPERTIES LABELS "planning" DISCOVERY_TIMEOUT 60)

add_executable(engine_tests
  engine/replay_file_test.cpp
  engine/input_file_test.cpp
  engine/temporary_file_test.cpp
  engine/atomic_output_test.cpp
  engine/staged_file_test.cpp
  engine/printable_text_test.cpp
  engine/replay_rules_test.cpp
  engine/replay_obstacles_test.cpp
  engine/replay_member_forces_test.cpp
  engine/recorder_test.cpp
  engine/rotor_bank_test.cpp
  engine/latch_loads_test.cpp
  engine/plant_uncertainty_test.cpp
  engine/random_stream_test.cpp
  engine/initial_contacts_test.cpp
  engine/body_model_test.cpp
  engine/merge_test.cpp
  engine/simulation_test.cpp
  engine/event_json_test.cpp
  engine/step_executor_test.cpp
  engine/simulation_ground_test.cpp
  engine/simulation_faults_test.cpp
  engine/fault_agreement_test.cpp
  engine/demand_test.cpp
  engine/simulation_docking_test.cpp
  engine/simulation_lqr_spec_test.cpp
  engine/body_runtime_test.cpp
  engine/drag_test.cpp
  engine/linearize_test.cpp
  engine/lqr_controller_test.cpp
  engine/attitude_step_response_test.cpp
  engine/docking_test.cpp
  engine/simulation_collisions_test.cpp
  engine/rotation_vector_test.cpp
)
target_link_libraries(engine_tests PRIVATE ftasim_engine fmt::fmt GTest::gtest_main)
gtest_discover_tests(engine_tests PROPERTIES LABELS "engine" DISCOVERY_TIMEOUT 60)

# The Bullet adapter's own suite (tests/engine/bullet/), the one test folder that may include
# Bullet's headers (the constraint's header is Bullet's types); labelled with the engine's.
add_executable(bullet_tests
  engine/bullet/physics_world_test.cpp
  engine/bullet/physics_world_shards_test.cpp
  engine/bullet/physics_world_obstacles_test.cpp
  engine/bullet/slot_pull_constraint_test.cpp
)
target_link_libraries(bullet_tests PRIVATE ftasim_engine PkgConfig::BULLET fmt::fmt GTest::gtest_main)
gtest_discover_tests(bullet_tests PROPERTIES LABELS "engine" DISCOVERY_TIMEOUT 60)

add_executable(tools_tests
  tools/scenario/yaml_reader_test.cpp
  tools/scenario/yaml_text_test.cpp
  tools/scenario/scenario_loader_test.cpp
  tools/scenario/scenario_loader_ground_test.cpp
  tools/scenario/scenario_loader_obstacles_test.cpp
  tools/scenario/scenario_writer_test.cpp
  tools/scenario/rotor_commands_csv_test.cpp
  tools/scenario/docking_scenarios_test.cpp
  tools/scenario/thread_identity_test.cpp
  tools/scenario/state_restore_test.cpp
  tools/scenario/latch_loads_docking_test.cpp
  tools/batch/batch_sampling_test.cpp
  tools/batch/batch_statistics_test.cpp
  tools/batch/key_path_test.cpp
  tools/batch/success_expression_test.cpp
  tools/batch/batch_file_test.cpp
  tools/batch/batch_run_test.cpp
  tools/batch/batch_flight_test.cpp
  tools/batch/batch_runner_test.cpp
  tools/cli/cli_test.cpp
  tools/cli/run_command_test.cpp
  tools/cli/state_file_test.cpp
  tools/cli/run_profile_test.cpp
  tools/cli/thread_count_test.cpp
  tools/cli/run_progress_test.cpp
  tools/cli/interrupt_test.cpp
  tools/cli/replay_command_test.cpp
  tools/cli/render_command_test.cpp
  tools/cli/render_signal_test.cpp
  tools/plan/scenario_plan_test.cpp
)
target_link_libraries(tools_tests PRIVATE ftasim_tools GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE
  FTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FTASIM_BINARY="$<TARGET_FILE:ftasim>")
add_dependencies(tools_tests ftasim)
gtest_discover_tests(tools_tests PROPERTIES LABELS "tools" DISCOVERY_TIMEOUT 60)

# The renderer's output: PNG files, numbered PNG sequences, and MP4s through ffmpeg (checked with
# ffprobe; both come with Debian's ffmpeg). libpng is linked to write test inputs of other kinds.
find_package(PNG REQUIRED)
add_executable(render_tests
  tools/render/png_file_test.cpp
  tools/render/frame_sink_test.cpp
  tools/render/renderer_test.cpp
  tools/render/fxaa_test.cpp
  tools/render/replay_scene_test.cpp
  tools/render/replay_values_test.cpp
  tools/render/font_atlas_test.cpp
  tools/render/truss_scene_test.cpp
  tools/render/force_ramp_test.cpp
  tools/render/replay_scene_forces_test.cpp
)
target_link_libraries(render_tests PRIVATE ftasim_render ftasim_render_output PNG::PNG GTest::gtest_main)
target_compile_definitions(render_tests PRIVATE
  FTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FTASIM_BINARY="$<TARGET_FILE:ftasim>")
add_dependencies(render_tests ftasim)
gtest_discover_tests(render_tests PROPERTIES LABELS "tools" DISCOVERY_TIMEOUT 60)

# The MuJoCo baseline of `ftasim bench` against assembly/ and the engine (no timings asserted).
add_executable(bench_tests
  tools/bench/mujoco_scene_test.cpp
  tools/bench/hover_bench_test.cpp
  tools/bench/bench_command_test.cpp
)
target_link_libraries(bench_tests PRIVATE ftasim_tools GTest::gtest_main)
target_compile_definitions(bench_tests PRIVATE
  FTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FTASIM_BINARY="$<TARGET_FILE:ftasim>")
add_dependencies(bench_tests ftasim)
gtest_discover_tests(bench_tests PROPERTIES LABELS "tools" DISCOVERY_TIMEOUT 60)

# tools/plot.py on the outputs of `ftasim run scenarios/default.yaml` (tests/tools/plot_test.py
# runs both and checks the four PNGs and the one-line errors).
add_test(NAME plot_script
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_test.py $<TARGET_FILE:ftasim> ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/plot_script_out)
set_tests_properties(plot_script PROPERTIES LABELS tools TIMEOUT 300)

# tools/fault_tolerance_study.py end to end on a few sets of level 1: it must draw its figure
# through `ftasim analyze hover` (a broken key or flag exits 2).
add_test(NAME fault_tolerance_study
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/fault_tolerance_study.py $<TARGET_FILE:ftasim> --levels 1 --sets 3 --level3-sets 1
          --out ${CMAKE_BINARY_DIR}/fault_tolerance_study.png)
set_tests_properties(fault_tolerance_study PROPERTIES LABELS tools TIMEOUT 300)

# tools/fault_analysis_plots.py end to end on level 1 at two masses: its figure through
# `ftasim analyze faults` and `analyze hover` (a broken key or flag exits 2).
add_test(NAME fault_analysis_plots
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/fault_analysis_plots.py $<TARGET_FILE:ftasim> --levels 1 --masses 1 1.5
          --out ${CMAKE_BINARY_DIR}/fault_analysis_plots.png)
set_tests_properties(fault_analysis_plots PROPERTIES LABELS tools TIMEOUT 300)

# tools/truss_force_plots.py end to end on level 1, three payloads per case: its figure through
# `ftasim analyze truss` (a broken key or flag exits 2).
add_test(NAME truss_force_plots
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/truss_force_plots.py $<TARGET_FILE:ftasim> --level 1 --max-payload-kg 10
          --step-kg 5 --out ${CMAKE_BINARY_DIR}/truss_force_plots.png)
set_tests_properties(truss_force_plots PROPERTIES LABELS tools TIMEOUT 300)

# tools/latch_load_plots.py end to end: the manoeuvre scenario's latch loads, then its figure
# beside the static top case (`ftasim analyze truss`; a broken column, key or flag exits 2).
add_test(NAME latch_load_plots
  COMMAND sh -c "'$<TARGET_FILE:ftasim>' run '${PROJECT_SOURCE_DIR}/scenarios/loads_level2_manoeuvre.yaml' --out '${CMAKE_BINARY_DIR}/latch_load_plots' >/dev/null && python3 '${PROJECT_SOURCE_DIR}/tools/latch_load_plots.py' '$<TARGET_FILE:ftasim>' '${CMAKE_BINARY_DIR}/latch_load_plots' --out '${CMAKE_BINARY_DIR}/latch_load_plots.png'")
set_tests_properties(latch_load_plots PROPERTIES LABELS tools TIMEOUT 300)

# The control margin against Qhull's hull of the zonotope's 2^n vertices, 4 to 10 live rotors
# (tests/tools/control_margin_hull_test.py; scipy from tools/deps.sh).
add_test(NAME control_margin_hull
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/control_margin_hull_test.py $<TARGET_FILE:ftasim>)
set_tests_properties(control_margin_hull PROPERTIES LABELS tools TIMEOUT 300)

# One test per file of scenarios/ (globbed, so a new file is covered): `ftasim run` must exit 0
# and end as tests/tools/scenario_expectations.json says (default: "status": "ok", no crash,
# final_position_error_m below 0.05 m; tests/tools/scenario_runs_test.py).
file(GLOB _scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
foreach(_scenario IN LISTS _scenario_files)
  get_filename_component(_name ${_scenario} NAME_WE)
  add_test(NAME scenario_run.${_name}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/scenario_runs_test.py $<TARGET_FILE:ftasim> ${_scenario}
            ${CMAKE_BINARY_DIR}/scenario_runs/${_name} ${CMAKE_CURRENT_SOURCE_DIR}/tools/scenario_expectations.json)
  set_tests_properties(scenario_run.${_name} PROPERTIES LABELS scenarios TIMEOUT 300)
endforeach()

# The robustness suite: seeded mutants of scenario files, CSVs and replays, special files, extreme
# flags and signals against the ftasim binary (label `robustness`; a few minutes at most).
add_executable(robustness_tests
  robustness/mutants.cpp
  robustness/robustness_test.cpp
)
target_link_libraries(robustness_tests PRIVATE ftasim_engine fmt::fmt GTest::gtest_main)
target_compile_definitions(robustness_tests PRIVATE
  FTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FTASIM_BINARY="$<TARGET_FILE:ftasim>")
add_dependencies(robustness_tests ftasim)
gtest_discover_tests(robustness_tests PROPERTIES LABELS "robustness" DISCOVERY_TIMEOUT 60)

# Every scenario's outputs, byte for byte, against the SHA-256 fixture
# (tests/tools/scenario_output_hashes.json): a refactor keeps them unless its commit says why not.
add_test(NAME scenario_output_hashes
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/scenario_output_hashes_test.py $<TARGET_FILE:ftasim>
          ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/scenario_hashes)
set_tests_properties(scenario_output_hashes PROPERTIES LABELS scenarios TIMEOUT 600)

# Who may include whom (docs/architecture.md, "Libraries"): Bullet only in the adapter, assembly/
# without Bullet, TBB, OMPL or EGL, the renderer on the replay leaf alone; and, from the compile
# commands, no source outside the adapter compiled with Bullet's include folder. The folders and
# sources come from the targets, so the check follows the CMake files.
add_test(NAME include_boundaries
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/include_boundaries_test.py ${PROJECT_SOURCE_DIR}
          --compile-commands ${CMAKE_BINARY_DIR}/compile_commands.json
          "--bullet-includes=$<JOIN:${BULLET_INCLUDE_DIRS},,>"
          --adapter-dir $<TARGET_PROPERTY:ftasim_bullet,SOURCE_DIR>
          --replay-dir $<TARGET_PROPERTY:ftasim_replay,SOURCE_DIR>
          "--replay-sources=$<JOIN:$<TARGET_PROPERTY:ftasim_replay,SOURCES>,,>")
set_tests_properties(include_boundaries PROPERTIES LABELS engine TIMEOUT 60)

# No allocation in a step without a merge or an event (issue 11). Its own executable: it replaces
# the global operator new/delete and malloc with counting versions, which must not leak into the
# other suites. ENABLE_EXPORTS (-rdynamic) names the engine's functions in the allocation traces.
add_executable(step_allocation_tests engine/step_allocation_test.cpp)
target_link_libraries(step_allocation_tests PRIVATE ftasim_tools fmt::fmt GTest::gtest_main)
target_compile_definitions(step_allocation_tests PRIVATE FTASIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(step_allocation_tests PROPERTIES ENABLE_EXPORTS ON)
gtest_discover_tests(step_allocation_tests PROPERTIES LABELS "engine" DISCOVERY_TIMEOUT 60)
