# Test executables by tag: [unit], [verification], [mpi]; MPI tests run at 1, 2, 3, 4 ranks.
add_subdirectory(config)

set(PYROBED_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")

# pyrobed_cli_test(NAME EXIT code MATCH regex COMMAND cmd...): passes when cmd exits with `code`
# and its output (stdout + stderr) matches the Python regex (tests/support/expect_cli.py; '.'
# matches newlines). ctest's PASS_REGULAR_EXPRESSION alone ignores the exit code and WILL_FAIL
# accepts any failure, a crash included. Runs with the MPI environment.
function(pyrobed_cli_test name)
  cmake_parse_arguments(T "" "EXIT;MATCH" "COMMAND" ${ARGN})
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/support/expect_cli.py
    ${T_EXIT} ${T_MATCH} ${T_COMMAND})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
endfunction()

add_executable(test_dem
  support/mpi_main.cpp
  dem/test_close_pairs.cpp
  dem/test_collisions.cpp
  dem/test_granular_gas.cpp
  dem/test_guards.cpp
  dem/test_insertion.cpp
  dem/test_light_contacts.cpp
  dem/test_load_balance.cpp
  dem/test_pair_forces.cpp)
target_include_directories(test_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_dem PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
add_test(NAME dem_verification COMMAND test_dem "[verification]")
add_test(NAME dem_unit COMMAND test_dem "[unit]")
set_tests_properties(dem_verification dem_unit PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")

add_executable(test_mpi support/mpi_main.cpp mpi/test_parallel.cpp mpi/test_light_parallel.cpp)
target_include_directories(test_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_mpi PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
# pyrobed_mpi_tests(NAME TARGET [ARGS...]): ctest entries NAME_np1 .. NAME_np4 running TARGET
# under mpiexec at 1-4 ranks (label mpi, run in the current binary directory).
function(pyrobed_mpi_tests name target)
  foreach(np 1 2 3 4)
    add_test(NAME ${name}_np${np}
      COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
        $<TARGET_FILE:${target}> ${ARGN})
    set_tests_properties(${name}_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endfunction()
pyrobed_mpi_tests(mpi test_mpi)

# Command-line tests: the pyrobed binary on the demo case.
set(PYROBED_DEMO ${PROJECT_SOURCE_DIR}/cases/demo/demo.toml)
pyrobed_cli_test(cli_check EXIT 0 MATCH "total +8928.*sand-sand +t_c = 2.45[0-9]*e-05 +s +t_c/dt = 24.5.*blocks [0-9] x 1 x [0-9]"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_DEMO} --ranks 4)
# the demo softens light pairs (stability.min_tc_steps = 10): without the limit, dt = 1e-5 s is refused
pyrobed_cli_test(cli_check_low_tc EXIT 2 MATCH "t_c/dt = 2.45 +ERROR: below stability.tc_ratio_error"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_DEMO} --set time.dt_s=1e-5
  --set stability.min_tc_steps=0)
# the collision-time limit (docs/light-particles.md) lifts the same pairs to 10 steps and says so
pyrobed_cli_test(cli_check_min_tc_steps EXIT 0 MATCH "sand-sand +t_c = 0.0001 +s +t_c/dt = 10 .*softened by stability.min_tc_steps from t_c = 2.453e-05 s, t_c/dt = 2.45"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_DEMO} --set time.dt_s=1e-5
  --set stability.min_tc_steps=10)
set(PYROBED_COLDFLOW ${PROJECT_SOURCE_DIR}/cases/hu2019/coldflow.toml)
pyrobed_cli_test(cli_check_gas EXIT 0 MATCH "grid 20 x 4 x 176 cells of 1.905 x 1.25 x 1.948 mm.*smallest cell / largest diameter 2.4 \\(ok.*10 DEM steps.*inlet z_lo: 0.36 m/s after a ramp of 0.05 s"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_COLDFLOW})
# the gas solver's own blocks: 176 z-layers in 3-cell bins over 3 ranks, 60 / 57 / 59 layers
pyrobed_cli_test(cli_check_gas_blocks EXIT 0 MATCH "gas solver: its own blocks 1 x 1 x 3 balanced by cell count \\(max/mean cells 1.023\\), cuts in cells: z 0 60 117 176"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_COLDFLOW} --ranks 3)
# the feeders and removal of the paper's reactive case (docs/feeding.md), numbers recomputed from
# the case file; an entry velocity that over-fills the port gives the warning
set(PYROBED_PYROLYSIS ${PROJECT_SOURCE_DIR}/cases/hu2019/pyrolysis.toml)
add_test(NAME cli_check_feeders COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/feeding/check_report.py $<TARGET_FILE:pyrobed> ${PYROBED_PYROLYSIS} paper)
add_test(NAME cli_check_feeders_overfull COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/feeding/check_report.py $<TARGET_FILE:pyrobed> ${PYROBED_PYROLYSIS}
  overfull --set feeders[0].velocity_m_s=5e-4)
pyrobed_cli_test(cli_check_gas_cells_too_small EXIT 2
  MATCH "coldflow.toml: gas.cells = \\[20, 10, 176\\]: grid cell size 0.5 mm along y is smaller than the largest particle diameter 0.52 mm"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_COLDFLOW} --set gas.cells=[20,10,176])
pyrobed_cli_test(cli_run_gas_cells_too_small EXIT 2 MATCH "coldflow.toml: gas.cells = \\[20, 10, 176\\]: grid cell size 0.5 mm along y is smaller than the largest particle diameter 0.52 mm"
  COMMAND $<TARGET_FILE:pyrobed> run ${PYROBED_COLDFLOW}
  --set gas.cells=[20,10,176] --out ${CMAKE_CURRENT_BINARY_DIR}/runs/cells_too_small)
# The start-up particle check, shared by check and run (engine/simulation/particle_check.hpp):
# a particle file's particles outside the domain, coincident pairs and deep overlaps are input
# errors (exit 2) naming the CSV line; the run stops the coincident pair the same way (it used to
# end in a NaN at step 0). The settled bed of the benchmarks (84,456 grains) passes.
set(PYROBED_PARTICLE_FILE ${CMAKE_CURRENT_SOURCE_DIR}/check/particle_file.toml)
pyrobed_cli_test(cli_check_particles_clean EXIT 0
  MATCH "total +5 .*inside the domain, no coincident pair, no overlap above stability.overlap_error"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_PARTICLE_FILE})
pyrobed_cli_test(cli_check_particles_outside EXIT 2
  MATCH "ERROR: initial particles: 1 particle outside the domain\n  [^\n]*check/outside.csv:3: particle 2 at [(]0.004, 0.005, -0.002[)] m, radius 0.0005 m lies outside the domain and overlaps the z wall by 0.0025 m, more than stability.overlap_warn = 0.05 of its diameter [(]domain z from 0 to 0.01 m[)]"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_PARTICLE_FILE} --set insert[0].file=outside.csv)
pyrobed_cli_test(cli_check_particles_coincident EXIT 2
  MATCH "ERROR: initial particles: 1 coincident pair\n  coincident particles [(]distance 0[)]: [^\n]*coincident.csv:4: particle 2 at [(]0.004, 0.005, 0.0005[)] m, radius 0.0005 m. and [^\n]*coincident.csv:6: particle 4 "
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_PARTICLE_FILE} --set insert[0].file=coincident.csv)
pyrobed_cli_test(cli_check_particles_overlapping EXIT 2
  MATCH "ERROR: initial particles: 1 pair overlapping above stability.overlap_error\n  overlapping particles: [^\n]*overlapping.csv:3: particle 2 [^\n]*overlapping.csv:4: particle 3 at [(]0.0046, 0.005, 0.0005[)] m, radius 0.0005 m. overlap 40 % of the smaller diameter, above stability.overlap_error = 25 %"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_PARTICLE_FILE} --set insert[0].file=overlapping.csv)
pyrobed_cli_test(cli_run_particles_coincident EXIT 2
  MATCH "error: [^\n]*particle_file.toml: initial particles: 1 coincident pair\n  coincident particles [(]distance 0[)]: [^\n]*coincident.csv:4: "
  COMMAND $<TARGET_FILE:pyrobed> run ${PYROBED_PARTICLE_FILE} --set insert[0].file=coincident.csv
  --out ${CMAKE_CURRENT_BINARY_DIR}/runs/particles_coincident)
add_test(NAME cli_check_particles_settled_bed COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/check/settled_bed_check.py $<TARGET_FILE:pyrobed>
  ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/check_settled_bed)
set_tests_properties(cli_check_particles_settled_bed PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
# The bounded fuzz run (tests/fuzz/fuzz_cases.py, docs/verification.md "Fuzzing"): 90 random
# cases (check, then a few steps of run) and 70 malformed files, two at a time, about 2
# minutes on 2 cores; a failing case's file and command are printed and kept in fuzz_work/.
add_test(NAME fuzz_cases COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_cases.py
  --pyrobed $<TARGET_FILE:pyrobed> --cases ${PROJECT_SOURCE_DIR}/cases --seed 16 --count 90
  --malformed 70 --minutes 4 --jobs 2 --work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
set_tests_properties(fuzz_cases PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" TIMEOUT 600)
# resume after a change of the analysis configuration: refused with the remedy, then
# --restart-analysis keeps the old results aside and starts the analysis afresh
set(PYROBED_REANALYSIS ${CMAKE_CURRENT_BINARY_DIR}/runs/reanalysis)
add_test(NAME cli_reanalysis_run COMMAND pyrobed run ${PYROBED_DEMO} --overwrite --set time.steps=200
  --set analysis.window_steps=200 --out ${PYROBED_REANALYSIS})
pyrobed_cli_test(cli_reanalysis_refused EXIT 2 MATCH "another analysis configuration.*--restart-analysis' starts the analysis afresh"
  COMMAND $<TARGET_FILE:pyrobed> resume ${PYROBED_REANALYSIS}
  --set time.steps=300 --set analysis.height_bins=20)
set_tests_properties(cli_reanalysis_refused PROPERTIES DEPENDS cli_reanalysis_run)
pyrobed_cli_test(cli_reanalysis_restart EXIT 0 MATCH "analysis starts afresh at step 200 .*analysis.until_200.*output: "
  COMMAND $<TARGET_FILE:pyrobed> resume ${PYROBED_REANALYSIS}
  --set time.steps=300 --restart-analysis)
set_tests_properties(cli_reanalysis_restart PROPERTIES DEPENDS cli_reanalysis_refused)
# a new run into a directory with an earlier run's checkpoints is refused (resume would mix them)
pyrobed_cli_test(cli_run_into_earlier_run EXIT 2 MATCH "holds the checkpoints of an earlier run .*'pyrobed resume .*--overwrite deletes"
  COMMAND $<TARGET_FILE:pyrobed> run ${PYROBED_DEMO} --set time.steps=10
  --out ${PYROBED_REANALYSIS})
set_tests_properties(cli_run_into_earlier_run PROPERTIES DEPENDS cli_reanalysis_restart)
pyrobed_cli_test(cli_bad_override EXIT 2 MATCH "--set time.step=5: unknown key 'time.step'; did you mean 'time.steps'\\?"
  COMMAND $<TARGET_FILE:pyrobed> run ${PYROBED_DEMO} --set time.step=5)
pyrobed_cli_test(cli_run_demo_short EXIT 0 MATCH "       300 .*output: .*runs/demo1 \\(log.txt"
  COMMAND $<TARGET_FILE:pyrobed> run ${PYROBED_DEMO} --overwrite --set time.steps=300
  --set output.thermo_every=100 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1)
pyrobed_cli_test(cli_run_demo_mpi EXIT 0 MATCH "on 2 simulation rank\\(s\\), 1 analysis rank\\(s\\).*output: "
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:pyrobed>
  run ${PYROBED_DEMO} --overwrite --set time.steps=300 --analysis-ranks 1 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/demo2)

set_tests_properties(cli_run_demo_short PROPERTIES FIXTURES_SETUP demo_run)
set(PYROBED_DEMO_CKPT ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1/checkpoints/checkpoint_000000000300.h5)
pyrobed_cli_test(cli_inspect EXIT 0 MATCH "step +300.*particles +8928.*particles/position +\\[8928 x 3\\].*checksums +OK"
  COMMAND $<TARGET_FILE:pyrobed> inspect ${PYROBED_DEMO_CKPT})
set_tests_properties(cli_inspect PROPERTIES FIXTURES_REQUIRED demo_run)
pyrobed_cli_test(cli_export_vtk EXIT 0 MATCH "checkpoint_000000000300.h5 -> .*vtk_checkpoints/particles_000000000300.pvtp"
  COMMAND $<TARGET_FILE:pyrobed> export-vtk ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1)
set_tests_properties(cli_export_vtk PROPERTIES FIXTURES_REQUIRED demo_run)
pyrobed_cli_test(cli_monitor_once EXIT 0 MATCH "finished.*100.0 %.*height_profile"
  COMMAND $<TARGET_FILE:pyrobed> monitor ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1 --once)
set_tests_properties(cli_monitor_once PROPERTIES FIXTURES_REQUIRED demo_run)

# Gas-particle verification through the command line (issue 4).
foreach(np 1 3)
  add_test(NAME verify_packed_bed_np${np} COMMAND /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/verify/packed_bed.py $<TARGET_FILE:pyrobed>
    ${PROJECT_SOURCE_DIR}/cases/verify/packed_bed_random.toml
    ${CMAKE_CURRENT_BINARY_DIR}/runs/packed_bed_np${np} ${MPIEXEC_EXECUTABLE} ${np})
  set_tests_properties(verify_packed_bed_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "verification;mpi" TIMEOUT 300)
endforeach()
# Thermal packed bed against a 1-D two-phase energy balance (issue 12), at 1 and 3 ranks.
foreach(np 1 3)
  add_test(NAME verify_packed_bed_thermal_np${np} COMMAND /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/verify/packed_bed_thermal.py $<TARGET_FILE:pyrobed>
    ${PROJECT_SOURCE_DIR}/cases/verify/packed_bed_thermal.toml
    ${CMAKE_CURRENT_BINARY_DIR}/runs/packed_bed_thermal_np${np} ${MPIEXEC_EXECUTABLE} ${np})
  set_tests_properties(verify_packed_bed_thermal_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "verification;mpi" TIMEOUT 600)
endforeach()
# The paper's bed with heat, reduced: stays at 773 K with the inlet at 773 K (0.1 K), cools
# within [300, 773] K with the inlet at 300 K (tests/verify/thermal_bed.py).
add_test(NAME verify_thermal_bed_np2 COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/verify/thermal_bed.py $<TARGET_FILE:pyrobed>
  ${PROJECT_SOURCE_DIR}/cases/hu2019/thermal_ci.toml ${CMAKE_CURRENT_BINARY_DIR}/runs/thermal_bed_np2
  ${MPIEXEC_EXECUTABLE} 2)
set_tests_properties(verify_thermal_bed_np2 PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS "verification;mpi" TIMEOUT 300)
add_test(NAME verify_settling_np1 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verify/settling.py
  $<TARGET_FILE:pyrobed> ${PROJECT_SOURCE_DIR}/cases/verify/settling_sand_50um.toml
  ${CMAKE_CURRENT_BINARY_DIR}/runs/settling_np1)
add_test(NAME verify_settling_np2 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/verify/settling.py
  $<TARGET_FILE:pyrobed> ${PROJECT_SOURCE_DIR}/cases/verify/settling_sand_50um.toml
  ${CMAKE_CURRENT_BINARY_DIR}/runs/settling_np2 ${MPIEXEC_EXECUTABLE} 2)
set_tests_properties(verify_settling_np1 verify_settling_np2 PROPERTIES
  ENVIRONMENT "${PYROBED_MPI_ENV}")
# Minimum fluidization of the paper's sand in a narrow bed, inlet ramped to 2 U_mf: plateau
# within 2 % of the bed weight / area, knee within 10 % of Ergun's U_mf (about 60 s at 1 rank).
add_test(NAME verify_min_fluidization_np1 COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/verify/min_fluidization.py $<TARGET_FILE:pyrobed>
  ${PROJECT_SOURCE_DIR}/cases/verify/min_fluidization.toml ${CMAKE_CURRENT_BINARY_DIR}/runs/min_fluidization_np1)
set_tests_properties(verify_min_fluidization_np1 PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS verify TIMEOUT 400)

# The paper's bed in cold flow, reduced (issue 4): coupled run on 2 simulation ranks + 1
# analysis rank, with gas VTK, checkpoints and the pressure drop in the thermo lines.
pyrobed_cli_test(cli_coldflow_ci EXIT 0 MATCH "bed_dP\\(Pa\\).*      2000 .*checkpoint \\(final\\).*output: "
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:pyrobed>
  run ${PROJECT_SOURCE_DIR}/cases/hu2019/coldflow_ci.toml --overwrite --analysis-ranks 1
  --out ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
# the gas analyses of that run (written by the analysis rank) plot
pyrobed_cli_test(cli_plot_bed EXIT 0 MATCH "runs/coldflow_ci/analysis/bed.png"
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_bed.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(cli_plot_bed PROPERTIES DEPENDS cli_coldflow_ci)
# instantaneous snapshots and the bubble count; the tool's own checks (hand-made maps, the VTK
# reader against the final checkpoint of the same step)
pyrobed_cli_test(cli_plot_snapshots EXIT 0 MATCH "3 snapshots, t = 0 .. 0.002 s.*runs/coldflow_ci/analysis/snapshots.png"
  COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/tools/plot_snapshots.py ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(cli_plot_snapshots PROPERTIES DEPENDS cli_coldflow_ci)
add_test(NAME tools_snapshots COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/tests/tools/test_snapshots.py ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(tools_snapshots PROPERTIES DEPENDS cli_coldflow_ci)

# bench/accuracy/run: the statistics of the run-time/error harness (batch means, crossings,
# noise threshold, recommendation, 32-rank prediction) on synthetic series with known answers;
# no pyrobed run (docs/accuracy.md)
add_test(NAME accuracy_self_test COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/bench/accuracy/run --self-test)
set_tests_properties(accuracy_self_test PROPERTIES PASS_REGULAR_EXPRESSION "self-test passed: [0-9]+ checks")

# run-service module tests (each directory defines its own executables and ctest entries;
# PYROBED_MPI_ENV above is visible to them)
foreach(module base checkpoint vtkio insitu monitor service grid coupling fluid cfd_dem thermal heat chemistry reacting
    feeding slurm stress regression)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
