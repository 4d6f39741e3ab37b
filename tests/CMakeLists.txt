find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file; the shared helpers (tests/support) bring the engine and the data
# folder (packings, scenes) as a definition. One thread each unless a test asks for a team itself
# (omp_set_num_threads): CTest runs as many tests at once as there are cores, and the engine's
# step threads from 512 grains, so two tests' teams would share the cores (their spinning threads
# then run several times slower: docs/benchmarks.md). The command line and the Python module choose
# by themselves (TeamChoice).
function(quicksand_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE quicksand_test_support GTest::gtest_main quicksand_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1)
endfunction()

# Engine physics (docs/physics.md sections 1-2).
quicksand_test(test_collision engine/collision_test.cpp)
quicksand_test(test_conservation engine/conservation_test.cpp)
quicksand_test(test_friction engine/friction_test.cpp)
quicksand_test(test_rolling engine/rolling_test.cpp)
quicksand_test(test_servo_stress engine/servo_stress_test.cpp)
quicksand_test(test_threads engine/threads_test.cpp)
quicksand_test(test_grain_order engine/grain_order_test.cpp)
quicksand_test(test_team_choice engine/team_choice_test.cpp)
quicksand_test(test_stability engine/stability_test.cpp)
quicksand_test(test_damping engine/damping_test.cpp)
quicksand_test(test_affine engine/affine_test.cpp)
target_link_libraries(test_damping PRIVATE quicksand_hdf5)  # edits a checkpoint

add_subdirectory(pore)

# The VTK analysis filters and their ParaView plugin (built on the ParaView route only).
if(QUICKSAND_WITH_PARAVIEW)
  add_subdirectory(vtkfilters)
endif()

# Scenes, run loop, checkpoints.
quicksand_test(test_scene engine/scene_test.cpp)
quicksand_test(test_scene_keys engine/scene_keys_test.cpp)
quicksand_test(test_run engine/run_test.cpp)
quicksand_test(test_memory_reserve engine/memory_reserve_test.cpp)
quicksand_test(test_allocation_failure engine/allocation_failure_test.cpp)
quicksand_test(test_checkpoint_integrity engine/checkpoint_integrity_test.cpp)
target_link_libraries(test_checkpoint_integrity PRIVATE quicksand_hdf5)  # edits a checkpoint
quicksand_test(test_snapshot_hook engine/snapshot_hook_test.cpp)
quicksand_test(test_measure engine/measure_test.cpp)
quicksand_test(test_protocol engine/protocol_test.cpp)
target_link_libraries(test_protocol PRIVATE quicksand_hdf5 nlohmann_json::nlohmann_json)  # reads series.h5, writes run.json
quicksand_test(test_contact_records engine/contact_records_test.cpp)
quicksand_test(test_cyclic engine/cyclic_test.cpp)
target_link_libraries(test_cyclic PRIVATE nlohmann_json::nlohmann_json)  # reads run.json

# The pore-water stage in the engine (docs/physics.md section 3): energy, squeeze, dt, scenes, restarts.
quicksand_test(test_pore_water engine/pore_water_test.cpp engine/pore_water_scene_test.cpp
               engine/pore_water_run_test.cpp engine/drainage_run_test.cpp engine/remesh_test.cpp)
target_link_libraries(test_pore_water PRIVATE nlohmann_json::nlohmann_json)  # reads run.json
# Pore water on lattices and coplanar wall layers: degenerate Delaunay ties.
quicksand_test(test_degenerate_mesh engine/degenerate_mesh_test.cpp)

# The triaxial protocol end to end on the quick scenes, three seeds each (the issue's acceptance).
quicksand_test(test_triaxial acceptance/triaxial_test.cpp)
target_compile_definitions(test_triaxial PRIVATE QUICKSAND_SCENES="${PROJECT_SOURCE_DIR}/scenes")

# The run directory's VTK files (export/) and the rendered frames (render/).
if(QUICKSAND_USES_VTK)
  quicksand_test(test_snapshot_files export/snapshot_files_test.cpp)
  target_link_libraries(test_snapshot_files PRIVATE quicksand_export quicksand_render VTK::IOXML)
  quicksand_test(test_render render/render_test.cpp)
  target_link_libraries(test_render PRIVATE quicksand_render VTK::IOXML VTK::IOImage VTK::CommonCore)
  target_compile_definitions(test_render PRIVATE QUICKSAND_BIN="$<TARGET_FILE:quicksand>")
  add_dependencies(test_render quicksand)
endif()

# The Qt viewer's window driven by Qt Test (tests/gui/viewer_test.cpp) on a run made here, under
# its own Xvfb (retried: X connections fail now and then on these machines).
if(QUICKSAND_BUILDS_VIEWER)
  add_executable(test_viewer gui/viewer_test.cpp)
  set_target_properties(test_viewer PROPERTIES AUTOMOC ON)
  target_link_libraries(test_viewer PRIVATE quicksand_gui Quicksand::Filters Qt5::Test VTK::IOImage
                                            quicksand_warnings)
  target_compile_definitions(test_viewer PRIVATE QUICKSAND_VIEWER_RUN="${CMAKE_CURRENT_BINARY_DIR}/gui/run"
                                                 QUICKSAND_VIEWER_LONG_RUN="${CMAKE_CURRENT_BINARY_DIR}/reliability/memory_flat"
                                                 QUICKSAND_VIEWER_TRIAXIAL_RUN="${CMAKE_CURRENT_BINARY_DIR}/gui/triaxial"
                                                 QUICKSAND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                 QUICKSAND_BIN="$<TARGET_FILE:quicksand>")
  add_dependencies(test_viewer quicksand)
  add_test(NAME gui.write_run COMMAND quicksand run ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny_pore.toml
                                      -o ${CMAKE_CURRENT_BINARY_DIR}/gui/run --overwrite)
  add_test(NAME gui.write_triaxial COMMAND quicksand run ${CMAKE_CURRENT_SOURCE_DIR}/data/view_triaxial.toml
                                           -o ${CMAKE_CURRENT_BINARY_DIR}/gui/triaxial --overwrite)
  set_tests_properties(gui.write_run gui.write_triaxial PROPERTIES FIXTURES_SETUP viewer_run)
  add_test(NAME gui.viewer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui/run_under_xvfb.sh $<TARGET_FILE:test_viewer>)
  set_tests_properties(gui.viewer PROPERTIES FIXTURES_REQUIRED "viewer_run;memory_run" TIMEOUT 300
    PASS_REGULAR_EXPRESSION "Totals: [0-9]+ passed, 0 failed")
endif()

find_program(QUICKSAND_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(QUICKSAND_PYTHON3 python3)

# The `quicksand` command end to end. quicksand_cli(NAME EXIT REGEX ARGS...) runs `quicksand ARGS`
# in tests/data and passes when its output matches REGEX and its exit code is EXIT
# (docs/commands.md, the exit codes): CTest's PASS_REGULAR_EXPRESSION alone would ignore the exit code.
function(quicksand_cli name exit_code regex)
  add_test(NAME ${name} COMMAND sh -c "\"$0\" \"$@\"; echo \"exit code $?\"" $<TARGET_FILE:quicksand> ${ARGN}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}.*exit code ${exit_code}\n")
endfunction()
set(cli_out ${CMAKE_CURRENT_BINARY_DIR}/cli)

quicksand_cli(cli.help 0 "run.*check" --help)
# A bad command line is bad input (exit 2), with CLI11's message (in every build: `render` and its
# options need VTK, below).
quicksand_cli(cli.bad_option 2 "Could not convert: --threads = x" check tiny_compress.toml -j x)
quicksand_cli(cli.no_subcommand 2 "A subcommand is required")
quicksand_cli(cli.check 0 "valid; 60 grains.*dt_crit" check tiny_compress.toml)
# The global -j also after the subcommand (docs/commands.md writes it there).
quicksand_cli(cli.threads_after_subcommand 0 "valid; 60 grains" check tiny_compress.toml -j 1)
# A kernel level this build or CPU does not run is bad input, said before the run starts.
quicksand_cli(cli.bad_kernel 2 "QUICKSAND_KERNEL=x86-64-v9: expected one of the kernel levels this build and CPU run: "
  run tiny_compress.toml -o ${cli_out}/bad_kernel)
set_tests_properties(cli.bad_kernel PROPERTIES ENVIRONMENT QUICKSAND_KERNEL=x86-64-v9)
quicksand_cli(cli.bad_team 2 "QUICKSAND_TEAM=sometimes: expected auto \\(the default\\) or always"
  run tiny_compress.toml -o ${cli_out}/bad_team)
set_tests_properties(cli.bad_team PROPERTIES ENVIRONMENT QUICKSAND_TEAM=sometimes)
quicksand_cli(cli.bad_scene 2
  "bad_scene.toml:7:[0-9]+: key 'material.restitution': expected a restitution coefficient in \\(0, 1\\], got 1.5"
  check bad_scene.toml)
quicksand_cli(cli.run 0 "completed 2000 steps.*checkpoint.h5" run tiny_compress.toml -o ${cli_out}/run --overwrite)
set_tests_properties(cli.run PROPERTIES FAIL_REGULAR_EXPRESSION "warning")  # 5 kPa: no overlap warning
# Exit code 3: a blow-up (dt 10 times the stability limit) keeps the last good state.
quicksand_cli(cli.blow_up 3 "the run blew up at step [0-9]+: .*The last good state \\(step [0-9]+\\) is in .*checkpoint.h5; lower run.dt or run.dt_safety"
  run blow_up.toml -o ${cli_out}/blow-up --overwrite)
# Overlaps that grow over many steps past the warning to the stop are a stress the contacts are not
# meant for, not an unstable step: the message says so instead of "lower run.dt".
quicksand_cli(cli.overlap_locked 3 "an overlap reached 0.01[0-9]* of the smaller radius \\(limits.overlap_stop = 0.01\\), [0-9]+ steps after the overlap warning.*not through an unstable step.*a larger material.kn"
  run overlap_locked.toml -o ${cli_out}/overlap-locked --overwrite)
# Exit code 4: a compression that does not come to rest says which criterion it misses.
quicksand_cli(cli.not_at_rest 4
  "did not come to rest in 20000 steps \\(compression.steps\\): not at rest: walls within [0-9.e+]+% of their targets \\(limit 1%\\), unbalanced force ratio .* of the elastic \\(limit 0.01\\); .*settling damping.*--restart "
  run tiny_not_at_rest.toml -o ${cli_out}/not-at-rest --overwrite)
# Exit code 130: SIGINT stops the run after the current step with a checkpoint to resume from.
add_test(NAME cli.interrupted COMMAND sh -c
  "\"$0\" run \"$1\" -o \"$2\" --overwrite & pid=$!; sleep 2; kill -INT $pid; wait $pid; echo \"exit code $?\""
  $<TARGET_FILE:quicksand> tiny_triaxial.toml ${cli_out}/interrupted WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli.interrupted PROPERTIES PASS_REGULAR_EXPRESSION
  "interrupted at step [0-9]+; resume with --restart .*interrupted/compression/checkpoint.h5.*exit code 130\n")
# The overlap warning says what it means and what to do.
quicksand_cli(cli.overlap_warning 0
  "warning: at step [0-9]+ an overlap reached 0.00[1-9][0-9]* of the smaller radius \\(limits.overlap_warn = 0.001\\), 10 times what the paper's grains reach at 5 kPa.*results may depend on their stiffness; check against a run with a larger material.kn.*completed 500 steps"
  run overlap_warn.toml -o ${cli_out}/overlap --overwrite)
# A triaxial run says what bounds each stage (the shear: its axial strain, not a step count).
quicksand_cli(cli.triaxial 0
  "300 grains, dt = [^\n]*until at rest, at most 1000000 steps\n.*at equilibrium.*stage 2/2: undrained shear to eps_z = 0.002.*300 grains, dt = [^\n]*, until eps_z = 0.002\n.*reached the axial strain 0.002"
  run tiny_triaxial.toml -o ${cli_out}/triaxial --overwrite)
set_tests_properties(cli.triaxial PROPERTIES FIXTURES_SETUP triaxial_run)
# `quicksand measure` on that run's two checkpoints against sums it does not make itself (the
# average-stress theorem at rest, p' + u_b = p undrained, E_kin from grains.csv), and bad input.
add_test(NAME cli.measure COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/measure_test.py
  $<TARGET_FILE:quicksand> ${cli_out}/triaxial ${cli_out}/measure)
set_tests_properties(cli.measure PROPERTIES FIXTURES_REQUIRED triaxial_run
  PASS_REGULAR_EXPRESSION "measure_test: passed" FAIL_REGULAR_EXPRESSION "FAIL")

# The viewer's bad input, headless: a view state with a bad key, a folder that holds no run.
if(QUICKSAND_BUILDS_VIEWER)
  quicksand_cli(cli.view_bad_state 2
    "bad_view_state.json: key 'camera/parallel_scale': expected half the view's height in m, > 0"
    view . --state bad_view_state.json --screenshot ${cli_out}/view.png)
  quicksand_cli(cli.view_not_a_run 2 "no_such_run: not a directory: expected a run directory"
    view no_such_run --screenshot ${cli_out}/view.png)
  quicksand_cli(cli.render_bad_frames 2 "--frames: expected last, all or a number of frames >= 1, got 0"
    render . --frames 0)
  quicksand_cli(cli.render_bad_colormap 2 "--colormap: rainbow not in \\{auto,viridis,cool-warm\\}"
    render . --colormap rainbow)
  # Every colour map draws (the viewer test checks the ranges; render_test the maps themselves).
  quicksand_cli(cli.render_colormaps 0 "pore_pressure_step_0000000200.png"
    render ${CMAKE_CURRENT_BINARY_DIR}/gui/run --colormap cool-warm --field pore_pressure volumetric_strain
    --size 320x240 -o ${cli_out}/frames_cool_warm)
  quicksand_cli(cli.render_range_inverted 2 "--range 5 1: expected LO below HI"
    render ${CMAKE_CURRENT_BINARY_DIR}/gui/run --range 5 1 -o ${cli_out}/frames_range)
  quicksand_cli(cli.render_cut_at_outside 2 "--cut-at: Value 1.5 not in range 0.000000 to 1.000000"
    render ${CMAKE_CURRENT_BINARY_DIR}/gui/run --cut-at 1.5 -o ${cli_out}/frames_cut)
  # A film's frames: the same colour range, the cut and the chains' threshold set.
  quicksand_cli(cli.render_fixed_range 0 "pore_pressure_step_0000000000.png.*pore_pressure_step_0000000200.png"
    render ${CMAKE_CURRENT_BINARY_DIR}/gui/run --frames all --range -10 10 --cut-at 0.3 --chains-above 0.02
    --size 320x240 -o ${cli_out}/frames_film)
  set_tests_properties(cli.render_range_inverted cli.render_cut_at_outside cli.render_fixed_range
    cli.render_colormaps PROPERTIES FIXTURES_REQUIRED viewer_run)
  quicksand_cli(cli.view_window_needs_screenshot 2 "--window requires --screenshot" view . --window)
  # The whole window, panels included, of the viewer test's run.
  quicksand_cli(cli.view_window_screenshot 0 "view_window.png"
    view ${CMAKE_CURRENT_BINARY_DIR}/gui/run --screenshot ${cli_out}/view_window.png --window --size 1000x700)
  set_tests_properties(cli.view_window_screenshot PROPERTIES FIXTURES_REQUIRED viewer_run)
endif()

# Exit code 2 at once (no grain drawn, measured 65 MB and 0.08 s) for a scene that cannot fit in memory.
quicksand_cli(cli.too_big 2
  "too_big.toml: key 'grains.count': 1000000000 grains need about [0-9.]+ TB of memory \\(4.5 kB per grain with pore water\\), and [0-9.]+ [kMGT]B is available: expected at most about [0-9]+ grains on this machine"
  check too_big.toml)
set_tests_properties(cli.too_big PROPERTIES TIMEOUT 20)
# A run refused before it writes anything leaves no trace: not the directory it made, nor its lock
# in a directory that was there.
add_test(NAME cli.refused_run_leaves_nothing COMMAND sh -c
  "rm -rf \"$1\"; \"$0\" run too_big.toml -o \"$1\" 2>/dev/null; echo \"exit code $?\"; test -e \"$1\" || echo 'no directory'; mkdir \"$1\" && \"$0\" run too_big.toml -o \"$1\" 2>/dev/null; test -d \"$1\" && ! test -e \"$1/run.lock\" && echo 'directory kept, no lock'"
  $<TARGET_FILE:quicksand> ${cli_out}/refused
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli.refused_run_leaves_nothing PROPERTIES TIMEOUT 20
  PASS_REGULAR_EXPRESSION "exit code 2\nno directory\ndirectory kept, no lock\n")
# Exit code 2 for grains that give no pore mesh (every cell a wall cell), naming the scene.
quicksand_cli(cli.no_pore_mesh 2
  "no_pore_mesh.toml: \\[pore_water\\]: the grains give no pore mesh: .*no cell is left: expected at least 4 grains"
  check no_pore_mesh.toml)


# Nothing lost, nothing silently wrong (docs/reliability.md): SIGKILL at random moments then
# --restart, three seeds of up to ten kills, and SIGINT; a disk that fills while series.csv or a
# snapshot is written (a file-size limit). Each continued run must leave the uninterrupted run's
# files byte for byte.
add_test(NAME reliability.kill_restart
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/kill_restart_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data/kill_restart.toml
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/kill_restart)
# The same across a triaxial run's stage switch (120 grains, eight kills for each of three seeds,
# a quarter just after the compression's end): both stages' files byte for byte.
add_test(NAME reliability.kill_triaxial
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/kill_triaxial_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data/kill_triaxial.toml
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/kill_triaxial)
# One writer per run directory: a second run into a directory being written (plain, --overwrite,
# or started at the same moment) exits 2 naming the holder and leaves the first run's files byte
# for byte; after the run ends or is killed the directory takes the next at once.
add_test(NAME reliability.one_writer
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/one_writer_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data/kill_triaxial.toml
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/one_writer)
# A long wet run's resident memory stays flat (60000 steps of 2000 wet grains, rows, snapshots and
# checkpoints): the last quarter's median within 2 MB of the second quarter's.
add_test(NAME reliability.memory_flat
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/memory_flat_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data/memory_flat.toml
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/memory_flat)
set_tests_properties(reliability.memory_flat PROPERTIES FIXTURES_SETUP memory_run)
# The ParaView plugin's memory over that run's 16 snapshots, stepped through three times with
# the filters and a render: within 5 MB from the first pass to the third.
if(QUICKSAND_WITH_PARAVIEW)
  add_test(NAME vtkfilters.plugin_memory
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vtkfilters/run_pvbatch.sh
            ${CMAKE_CURRENT_SOURCE_DIR}/vtkfilters/plugin_memory_test.py $<TARGET_FILE:QuicksandFilters>
            ${CMAKE_CURRENT_BINARY_DIR}/reliability/memory_flat/run.pvd)
  set_tests_properties(vtkfilters.plugin_memory PROPERTIES RUN_SERIAL TRUE FIXTURES_REQUIRED memory_run TIMEOUT 300
    PASS_REGULAR_EXPRESSION "plugin memory test passed")
endif()
add_test(NAME reliability.full_disk
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/full_disk_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/full_disk $<$<NOT:$<BOOL:${QUICKSAND_USES_VTK}>>:--no-snapshots>)
# Memory that runs out under an address-space limit mid-run: exit 1 naming the checkpoint, nothing
# half-written, the continuation the uninterrupted run's files.
add_test(NAME reliability.out_of_memory
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/out_of_memory_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/reliability/out_of_memory)
# 60 s of seeded mutations of the shipped scenes (edge values, cut lines, junk bytes) through
# `quicksand check`: exit 0 or 2 naming the file, never a signal or a hang (60 s each).
add_test(NAME reliability.scene_fuzz
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/scene_fuzz_test.py
          $<TARGET_FILE:quicksand> ${PROJECT_SOURCE_DIR}/scenes
          ${CMAKE_CURRENT_BINARY_DIR}/reliability/scene_fuzz --seed 1 --budget 60 --timeout 60)
# Every numeric key at NaN, +-inf, +-1e308, a denormal, -0.0, 0 and -1 through `quicksand check`:
# exit 0 or 2 naming the file, NaN and the infinities always refused (docs/reliability.md's table).
add_test(NAME reliability.key_limits
  COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/key_limits_test.py
          $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_BINARY_DIR}/reliability/key_limits)
set_tests_properties(reliability.kill_restart reliability.kill_triaxial reliability.one_writer reliability.memory_flat reliability.full_disk reliability.out_of_memory reliability.scene_fuzz reliability.key_limits PROPERTIES
  PASS_REGULAR_EXPRESSION "\nPASS\n" FAIL_REGULAR_EXPRESSION "FAIL" TIMEOUT 900)

# `quicksand study speed-accuracy` end to end on a 300-grain sample (tests/study/study_test.py):
# a blow-up is a row, the skin changes nothing but the cost, knob n compresses per N, kw, nc and
# the constant-volume shortcut take effect, the drained variants keep their water balance, bad input.
foreach(study_case dt skin n kw nc volume k bad_input)
  add_test(NAME study.${study_case}
    COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/study/study_test.py
            $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data ${study_case})
  set_tests_properties(study.${study_case} PROPERTIES PASS_REGULAR_EXPRESSION "study ${study_case}: passed")
endforeach()

# The grading study's tables in docs/results.md against its stored summary, docs/results/grading_runs.csv.
add_test(NAME study.grading_table COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/study/grading_table_test.py
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/study/grading_table)
set_tests_properties(study.grading_table PROPERTIES PASS_REGULAR_EXPRESSION "grading_table_test: passed")

# `quicksand plot` on hand-written runs: a second panel where the stress scales differ over 10x.
add_test(NAME plot.scales COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/plot/plot_test.py
  $<TARGET_FILE:quicksand>)
set_tests_properties(plot.scales PROPERTIES PASS_REGULAR_EXPRESSION "plot_test: passed")

# Every relative link, image and repository path README.md and docs/*.md name exists.
add_test(NAME docs.links COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/structure/links_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.links PROPERTIES PASS_REGULAR_EXPRESSION "links_test: passed")
# The layers of docs/architecture.md: every #include of engine/, export/, render/ and vtkfilters/
# stays within what its layer may know.
add_test(NAME structure.layers COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/structure/layers_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(structure.layers PROPERTIES PASS_REGULAR_EXPRESSION "layers_test: passed")

# Every scene shipped in scenes/ is valid (`quicksand check`: keys, values, grains, box, dt).
file(GLOB_RECURSE shipped_scenes RELATIVE ${PROJECT_SOURCE_DIR}/scenes ${PROJECT_SOURCE_DIR}/scenes/*.toml)
foreach(scene ${shipped_scenes})
  add_test(NAME scenes.${scene} COMMAND quicksand check ${PROJECT_SOURCE_DIR}/scenes/${scene})
  set_tests_properties(scenes.${scene} PROPERTIES PASS_REGULAR_EXPRESSION "valid; [0-9]+ grains")
endforeach()

# Every shipped quick scene run with `quicksand run` and its outcome asserted (liquefies, hardens,
# locks, comes to rest, liquefies cyclically: tests/scenes/quick_scene_test.py), one thread each;
# locked.toml shears the loose run's sample, cyclic.toml mu0_0.1's. The acceptance test (test_triaxial) runs loose, dense and drained on seeds
# 1-3; a quick scene in neither list stops the configure, so a new one gets an outcome.
set(quick_scenes_run compress loose locked cyclic mu0_0.15 mu0_0.1 mu0_0.05)
set(quick_scenes_in_acceptance constant_volume dense drained loose)
file(GLOB quick_scene_files RELATIVE ${PROJECT_SOURCE_DIR}/scenes/quick ${PROJECT_SOURCE_DIR}/scenes/quick/*.toml)
foreach(file ${quick_scene_files})
  string(REGEX REPLACE "\\.toml$" "" name ${file})
  if(NOT name IN_LIST quick_scenes_run AND NOT name IN_LIST quick_scenes_in_acceptance)
    message(FATAL_ERROR "scenes/quick/${file} is run by no test: add its outcome to tests/scenes/quick_scene_test.py")
  endif()
endforeach()
set(quick_runs ${CMAKE_CURRENT_BINARY_DIR}/quick_scenes)
foreach(name ${quick_scenes_run})
  set(from "")
  if(name STREQUAL "locked")
    set(from ${quick_runs}/loose)
  elseif(name STREQUAL "cyclic")
    set(from ${quick_runs}/mu0_0.1)
  endif()
  add_test(NAME quick_scene.${name}
    COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scenes/quick_scene_test.py
            $<TARGET_FILE:quicksand> ${PROJECT_SOURCE_DIR}/scenes ${name} ${quick_runs} ${from})
  set_tests_properties(quick_scene.${name} PROPERTIES PASS_REGULAR_EXPRESSION "quick scene ${name}: passed"
    FAIL_REGULAR_EXPRESSION "FAIL" TIMEOUT 2400 PROCESSORS 1)
endforeach()
set_tests_properties(quick_scene.loose PROPERTIES FIXTURES_SETUP quick_loose)
set_tests_properties(quick_scene.locked PROPERTIES FIXTURES_REQUIRED quick_loose)
set_tests_properties(quick_scene.mu0_0.1 PROPERTIES FIXTURES_SETUP quick_medium)
set_tests_properties(quick_scene.cyclic PROPERTIES FIXTURES_REQUIRED quick_medium)

# ParaView Catalyst in situ (docs/catalyst.md): the example script during a wet run against the
# plugin on the snapshots the run wrote, broken scripts named, Live without a viewer. RUN_SERIAL:
# its renders and pvbatch open X connections, which fail beside other tests' load (vtkfilters/).
if(TARGET quicksand_catalyst)
  add_test(NAME catalyst.in_situ COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/catalyst/catalyst_test.py
    $<TARGET_FILE:quicksand> $<TARGET_FILE:QuicksandFilters> ${PROJECT_SOURCE_DIR}/examples/catalyst/stress_and_frame.py
    ${CMAKE_CURRENT_SOURCE_DIR}/catalyst/snapshot_stress.py ${CMAKE_CURRENT_SOURCE_DIR}/vtkfilters/run_pvbatch.sh
    ${CMAKE_CURRENT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/catalyst)
  set_tests_properties(catalyst.in_situ PROPERTIES PASS_REGULAR_EXPRESSION "catalyst_test: passed"
    FAIL_REGULAR_EXPRESSION "FAIL" TIMEOUT 900 RUN_SERIAL TRUE)
endif()

# `import quicksand` (docs/python.md): the module against the command, and the worked example,
# which shears quick_scene.loose's compressed sample and must record that run's own series.
if(QUICKSAND_WITH_PYTHON)
  add_test(NAME python.module COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/module_test.py
    $<TARGET_FILE:quicksand> ${CMAKE_CURRENT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/python_module)
  add_test(NAME python.example_liquefaction COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/example_test.py
    ${PROJECT_SOURCE_DIR}/examples/python/liquefaction.py ${quick_runs}/loose ${CMAKE_CURRENT_BINARY_DIR}/python_example)
  set_tests_properties(python.module python.example_liquefaction PROPERTIES
    ENVIRONMENT PYTHONPATH=${PROJECT_BINARY_DIR}/python FAIL_REGULAR_EXPRESSION "FAILED")
  set_tests_properties(python.module PROPERTIES PASS_REGULAR_EXPRESSION "module_test: passed")
  set_tests_properties(python.example_liquefaction PROPERTIES PASS_REGULAR_EXPRESSION "example_test: passed"
    FIXTURES_REQUIRED quick_loose TIMEOUT 1200)
endif()

# Distributed steps against one process, on 1 to 4 ranks (oversubscribed on a 2-core machine;
# OpenMPI refuses root, as CI runs, unless told).
if(QUICKSAND_USES_MPI)
  add_executable(test_mpi_domain mpi/domain_test.cpp)
  target_link_libraries(test_mpi_domain PRIVATE quicksand_test_support quicksand_mpi quicksand_hdf5 GTest::gtest
                                                quicksand_warnings)
  foreach(ranks 1 2 3 4)
    add_test(NAME Mpi.DomainOn${ranks}Ranks
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                     $<TARGET_FILE:test_mpi_domain> --ranks=${ranks})
    set_tests_properties(Mpi.DomainOn${ranks}Ranks PROPERTIES
      ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
      PROCESSORS ${ranks} TIMEOUT 600)  # a collective one rank missed hangs: seconds here, so a hang fails
  endforeach()
endif()
if(QUICKSAND_USES_MPI)
  # `mpiexec -n K quicksand run` against one process: the files byte for byte, a signal to one
  # rank, a continuation on other ranks, a pore mesh rebuilt on ranks.
  add_test(NAME Mpi.RunOnRanks COMMAND ${QUICKSAND_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_ranks_test.py
    $<TARGET_FILE:quicksand> ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/mpi_runs
    $<$<NOT:$<BOOL:${QUICKSAND_USES_VTK}>>:--no-snapshots>)
  set_tests_properties(Mpi.RunOnRanks PROPERTIES PROCESSORS 2 FIXTURES_SETUP rank_runs
    PASS_REGULAR_EXPRESSION "run_ranks_test: passed" FAIL_REGULAR_EXPRESSION "FAIL")
  if(QUICKSAND_WITH_PARAVIEW)
    # ParaView reads the 3-rank run's snapshot pieces as the one-process snapshots (pvbatch under
    # Xvfb, retried on a failed X connection: vtkfilters/run_pvbatch.sh).
    add_test(NAME Mpi.ParaViewReadsTheRanksPieces
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vtkfilters/run_pvbatch.sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi/pieces_in_paraview.py
        ${CMAKE_CURRENT_BINARY_DIR}/mpi_runs/snapshots_one/run.pvd ${CMAKE_CURRENT_BINARY_DIR}/mpi_runs/snapshots_ranks3/run.pvd)
    set_tests_properties(Mpi.ParaViewReadsTheRanksPieces PROPERTIES FIXTURES_REQUIRED rank_runs TIMEOUT 120
      RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "pieces test passed" FAIL_REGULAR_EXPRESSION "FAIL")
  endif()
endif()
