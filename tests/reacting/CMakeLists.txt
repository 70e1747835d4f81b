# Reacting particles through the engine (chemistry wired into the step), at 1-4 ranks.
add_executable(test_reacting ../support/mpi_main.cpp test_reacting.cpp)
target_include_directories(test_reacting PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_reacting PRIVATE pyrobed::simulation pyrobed::service pyrobed::checkpoint
  Catch2::Catch2 pyrobed_warnings)
add_test(NAME reacting_verification COMMAND test_reacting "[verification],[unit]")
set_tests_properties(reacting_verification PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}")
pyrobed_mpi_tests(reacting test_reacting "[mpi]")
target_compile_definitions(test_reacting PRIVATE PYROBED_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# The small reactive case through the command line: check (the pyrolysis summary), and a short
# run with an analysis rank (records and VTK carry the chemistry fields) that resumes.
set(PYROBED_REACTING_CASE ${PROJECT_SOURCE_DIR}/cases/reacting/hot_cellulose.toml)
pyrobed_cli_test(cli_check_reacting EXIT 0 MATCH "pyrolysis of cellulose.*at 773 K: k1 = 1166, k2 = 17.26, k3 = 0.8784 1/s.*shrinkage pattern 4"
  COMMAND $<TARGET_FILE:pyrobed> check ${PYROBED_REACTING_CASE})
pyrobed_cli_test(cli_run_reacting EXIT 0 MATCH "reactions .*output: .*runs/reacting"
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3 $<TARGET_FILE:pyrobed>
  run ${PYROBED_REACTING_CASE} --overwrite --set time.steps=300 --set checkpoint.every_steps=300
  --analysis-ranks 1 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting)
set_tests_properties(cli_run_reacting PROPERTIES FIXTURES_SETUP reacting_run)
pyrobed_cli_test(cli_resume_reacting EXIT 0 MATCH "resume: from .*checkpoint_000000000300.h5.*       400 "
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 2 $<TARGET_FILE:pyrobed>
  resume ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting --set time.steps=400)
set_tests_properties(cli_resume_reacting PROPERTIES FIXTURES_REQUIRED reacting_run)

# The budget of a reactive run with feeding and removal (docs/chemistry.md, "Budget").
add_executable(test_budget ../support/mpi_main.cpp test_budget.cpp)
target_include_directories(test_budget PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_budget PRIVATE pyrobed::simulation pyrobed::service pyrobed::checkpoint
  pyrobed_hdf5 Catch2::Catch2 pyrobed_warnings)
add_test(NAME budget_unit COMMAND test_budget "[unit]")
pyrobed_mpi_tests(budget test_budget "[mpi]")
# budget.csv of the run above after its resume: one line per thermo line, none duplicated
pyrobed_cli_test(cli_budget_reacting EXIT 0 MATCH "budget.csv: steps"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_budget_csv.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting 0 300 400)
set_tests_properties(cli_resume_reacting PROPERTIES FIXTURES_SETUP reacting_resumed)
set_tests_properties(cli_budget_reacting PROPERTIES FIXTURES_REQUIRED "reacting_run;reacting_resumed")

# live/status.json's yields: budget.csv's last line, after the resume above (simulation rank 0
# writes the status) and of a run whose analysis rank writes it (the status record carries them)
pyrobed_cli_test(cli_status_yields_reacting EXIT 0 MATCH "equal budget.csv"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_status_yields.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting)
set_tests_properties(cli_status_yields_reacting PROPERTIES
  FIXTURES_REQUIRED "reacting_run;reacting_resumed")
add_test(NAME cli_run_reacting_status COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe -np 3
  $<TARGET_FILE:pyrobed> run ${PYROBED_REACTING_CASE} --overwrite --set time.steps=300
  --set output.thermo_every=100 --analysis-ranks 1
  --out ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting_status)
set_tests_properties(cli_run_reacting_status PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  FIXTURES_SETUP reacting_status_run)
pyrobed_cli_test(cli_status_yields_analysis_rank EXIT 0 MATCH "equal budget.csv"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_status_yields.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/reacting_status)
set_tests_properties(cli_status_yields_analysis_rank PROPERTIES FIXTURES_REQUIRED reacting_status_run)

# `pyrobed report` (tools/report.py) on a short run of the reactive demo: 40 ms, cellulose fed
# from 20 ms (docs/report.md)
add_test(NAME cli_run_demo_report COMMAND $<TARGET_FILE:pyrobed> run
  ${PROJECT_SOURCE_DIR}/cases/demo/demo.toml --overwrite --set time.steps=40000
  --set output.vtk_every=0 --set analysis.age_max_s=0.04
  --out ${CMAKE_CURRENT_BINARY_DIR}/runs/demo_report)
set_tests_properties(cli_run_demo_report PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  FIXTURES_SETUP demo_report_run TIMEOUT 300)
pyrobed_cli_test(cli_report EXIT 0 MATCH "report: .* cold run refused"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py
  $<TARGET_FILE:pyrobed> ${CMAKE_CURRENT_BINARY_DIR}/runs/demo_report
  ${PROJECT_SOURCE_DIR}/cases/hu2019/coldflow.toml)
set_tests_properties(cli_report PROPERTIES FIXTURES_REQUIRED demo_report_run)
# the same on one rank (the simulation rank writes the status), with feeding and removal
pyrobed_cli_test(cli_status_yields_demo EXIT 0 MATCH "equal budget.csv"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_status_yields.py
  ${CMAKE_CURRENT_BINARY_DIR}/runs/demo_report --exits)
set_tests_properties(cli_status_yields_demo PROPERTIES FIXTURES_REQUIRED demo_report_run)
