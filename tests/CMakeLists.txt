# Test executables by tag: [unit], [verification], [mpi]; MPI tests run at 1, 2, 3, 4 ranks.
add_subdirectory(config)

set(PYROBED_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_mpi_yield_when_idle=1")

add_executable(test_dem
  support/mpi_main.cpp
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
add_test(NAME cli_check COMMAND pyrobed check ${PYROBED_DEMO} --ranks 4)
set_tests_properties(cli_check PROPERTIES
  PASS_REGULAR_EXPRESSION "total +8928.*sand-sand +t_c = 2.45[0-9]*e-05 +s +t_c/dt = 24.5.*blocks [0-9] x 1 x [0-9]")
# the demo softens light pairs (stability.min_tc_steps = 10): without the limit, dt = 1e-5 s is refused
add_test(NAME cli_check_low_tc COMMAND pyrobed check ${PYROBED_DEMO} --set time.dt_s=1e-5
  --set stability.min_tc_steps=0)
set_tests_properties(cli_check_low_tc PROPERTIES WILL_FAIL ON)
add_test(NAME cli_check_low_tc_message COMMAND pyrobed check ${PYROBED_DEMO} --set time.dt_s=1e-5
  --set stability.min_tc_steps=0)
set_tests_properties(cli_check_low_tc_message PROPERTIES
  PASS_REGULAR_EXPRESSION "t_c/dt = 2.45 +ERROR: below stability.tc_ratio_error")
# the collision-time limit (docs/light-particles.md) lifts the same pairs to 10 steps and says so
add_test(NAME cli_check_min_tc_steps COMMAND pyrobed check ${PYROBED_DEMO} --set time.dt_s=1e-5
  --set stability.min_tc_steps=10)
set_tests_properties(cli_check_min_tc_steps PROPERTIES PASS_REGULAR_EXPRESSION
  "sand-sand +t_c = 0.0001 +s +t_c/dt = 10 .*softened by stability.min_tc_steps from t_c = 2.453e-05 s, t_c/dt = 2.45")
set(PYROBED_COLDFLOW ${PROJECT_SOURCE_DIR}/cases/hu2019/coldflow.toml)
add_test(NAME cli_check_gas COMMAND pyrobed check ${PYROBED_COLDFLOW})
set_tests_properties(cli_check_gas PROPERTIES PASS_REGULAR_EXPRESSION
  "grid 20 x 4 x 176 cells of 1.905 x 1.25 x 1.948 mm.*smallest cell / largest diameter 2.4 \\(ok.*10 DEM steps.*inlet z_lo: 0.36 m/s after a ramp of 0.05 s")
# the gas solver's own blocks: 176 z-layers in 3-cell bins over 3 ranks, 60 / 57 / 59 layers
add_test(NAME cli_check_gas_blocks COMMAND pyrobed check ${PYROBED_COLDFLOW} --ranks 3)
set_tests_properties(cli_check_gas_blocks PROPERTIES PASS_REGULAR_EXPRESSION
  "gas solver: its own blocks 1 x 1 x 3 balanced by cell count \\(max/mean cells 1.023\\), cuts in cells: z 0 60 117 176")
# the feeders and removal of the paper's reactive case (docs/feeding.md), numbers recomputed from
# the case file; an entry velocity that over-fills the port gives the warning
set(PYROBED_PYROLYSIS ${PROJECT_SOURCE_DIR}/cases/hu2019/pyrolysis.toml)
add_test(NAME cli_check_feeders COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/feeding/check_report.py $<TARGET_FILE:pyrobed> ${PYROBED_PYROLYSIS} paper)
add_test(NAME cli_check_feeders_overfull COMMAND /usr/bin/python3
  ${CMAKE_CURRENT_SOURCE_DIR}/feeding/check_report.py $<TARGET_FILE:pyrobed> ${PYROBED_PYROLYSIS}
  overfull --set feeders[0].velocity_m_s=5e-4)
add_test(NAME cli_check_gas_cells_too_small COMMAND pyrobed check ${PYROBED_COLDFLOW}
  --set gas.cells=[20,10,176])
set_tests_properties(cli_check_gas_cells_too_small PROPERTIES WILL_FAIL ON)
add_test(NAME cli_run_gas_cells_too_small COMMAND pyrobed run ${PYROBED_COLDFLOW}
  --set gas.cells=[20,10,176] --out ${CMAKE_CURRENT_BINARY_DIR}/runs/cells_too_small)
set_tests_properties(cli_run_gas_cells_too_small PROPERTIES PASS_REGULAR_EXPRESSION
  "coldflow.toml: gas.cells = \\[20, 10, 176\\]: grid cell size 0.5 mm along y is smaller than the largest particle diameter 0.52 mm")
# resume after a change of the analysis configuration: refused with the remedy, then
# --restart-analysis keeps the old results aside and starts the analysis afresh
set(PYROBED_REANALYSIS ${CMAKE_CURRENT_BINARY_DIR}/runs/reanalysis)
add_test(NAME cli_reanalysis_run COMMAND pyrobed run ${PYROBED_DEMO} --overwrite --set time.steps=200
  --set analysis.window_steps=200 --out ${PYROBED_REANALYSIS})
add_test(NAME cli_reanalysis_refused COMMAND pyrobed resume ${PYROBED_REANALYSIS}
  --set time.steps=300 --set analysis.height_bins=20)
set_tests_properties(cli_reanalysis_refused PROPERTIES DEPENDS cli_reanalysis_run
  PASS_REGULAR_EXPRESSION "another analysis configuration.*--restart-analysis' starts the analysis afresh")
add_test(NAME cli_reanalysis_restart COMMAND pyrobed resume ${PYROBED_REANALYSIS}
  --set time.steps=300 --restart-analysis)
set_tests_properties(cli_reanalysis_restart PROPERTIES DEPENDS cli_reanalysis_refused
  PASS_REGULAR_EXPRESSION "analysis starts afresh at step 200 .*analysis.until_200.*output: ")
# a new run into a directory with an earlier run's checkpoints is refused (resume would mix them)
add_test(NAME cli_run_into_earlier_run COMMAND pyrobed run ${PYROBED_DEMO} --set time.steps=10
  --out ${PYROBED_REANALYSIS})
set_tests_properties(cli_run_into_earlier_run PROPERTIES DEPENDS cli_reanalysis_restart
  PASS_REGULAR_EXPRESSION "holds the checkpoints of an earlier run .*'pyrobed resume .*--overwrite deletes")
add_test(NAME cli_bad_override COMMAND pyrobed run ${PYROBED_DEMO} --set time.step=5)
set_tests_properties(cli_bad_override PROPERTIES
  PASS_REGULAR_EXPRESSION "--set time.step=5: unknown key 'time.step'; did you mean 'time.steps'\\?")
add_test(NAME cli_run_demo_short COMMAND pyrobed run ${PYROBED_DEMO} --overwrite --set time.steps=300
  --set output.thermo_every=100 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1)
set_tests_properties(cli_run_demo_short PROPERTIES
  PASS_REGULAR_EXPRESSION "       300 .*per-core|output: .*runs/demo1 \\(log.txt")
add_test(NAME cli_run_demo_mpi COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:pyrobed>
  run ${PYROBED_DEMO} --overwrite --set time.steps=300 --analysis-ranks 1 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/demo2)
set_tests_properties(cli_run_demo_mpi PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  PASS_REGULAR_EXPRESSION "on 2 simulation rank\\(s\\), 1 analysis rank\\(s\\).*output: ")

set_tests_properties(cli_run_demo_short PROPERTIES FIXTURES_SETUP demo_run)
set(PYROBED_DEMO_CKPT ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1/checkpoints/checkpoint_000000000300.h5)
add_test(NAME cli_inspect COMMAND pyrobed inspect ${PYROBED_DEMO_CKPT})
set_tests_properties(cli_inspect PROPERTIES FIXTURES_REQUIRED demo_run ENVIRONMENT "${PYROBED_MPI_ENV}"
  PASS_REGULAR_EXPRESSION "step +300.*particles +8928.*particles/position +\\[8928 x 3\\].*checksums +OK")
add_test(NAME cli_export_vtk COMMAND pyrobed export-vtk ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1)
set_tests_properties(cli_export_vtk PROPERTIES FIXTURES_REQUIRED demo_run ENVIRONMENT "${PYROBED_MPI_ENV}"
  PASS_REGULAR_EXPRESSION "checkpoint_000000000300.h5 -> .*vtk_checkpoints/particles_000000000300.pvtp")
add_test(NAME cli_monitor_once COMMAND pyrobed monitor ${CMAKE_CURRENT_BINARY_DIR}/runs/demo1 --once)
set_tests_properties(cli_monitor_once PROPERTIES FIXTURES_REQUIRED demo_run ENVIRONMENT "${PYROBED_MPI_ENV}"
  PASS_REGULAR_EXPRESSION "finished.*100.0 %.*height_profile")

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
add_test(NAME cli_coldflow_ci COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:pyrobed>
  run ${PROJECT_SOURCE_DIR}/cases/hu2019/coldflow_ci.toml --overwrite --analysis-ranks 1
  --out ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(cli_coldflow_ci PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  PASS_REGULAR_EXPRESSION "bed_dP\\(Pa\\).*      2000 .*checkpoint \\(final\\).*output: ")
# the gas analyses of that run (written by the analysis rank) plot
add_test(NAME cli_plot_bed COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_bed.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(cli_plot_bed PROPERTIES DEPENDS cli_coldflow_ci
  PASS_REGULAR_EXPRESSION "runs/coldflow_ci/analysis/bed.png")
# instantaneous snapshots and the bubble count; the tool's own checks (hand-made maps, the VTK
# reader against the final checkpoint of the same step)
add_test(NAME cli_plot_snapshots COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/tools/plot_snapshots.py ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(cli_plot_snapshots PROPERTIES DEPENDS cli_coldflow_ci
  PASS_REGULAR_EXPRESSION "3 snapshots, t = 0 .. 0.002 s.*runs/coldflow_ci/analysis/snapshots.png")
add_test(NAME tools_snapshots COMMAND /usr/bin/python3
  ${PROJECT_SOURCE_DIR}/tests/tools/test_snapshots.py ${CMAKE_CURRENT_BINARY_DIR}/runs/coldflow_ci)
set_tests_properties(tools_snapshots PROPERTIES DEPENDS cli_coldflow_ci)

# run-service module tests (each directory defines its own executables and ctest entries;
# PYROBED_MPI_ENV above is visible to them)
foreach(module base checkpoint vtkio insitu monitor service grid coupling fluid cfd_dem thermal heat chemistry reacting
    feeding slurm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
