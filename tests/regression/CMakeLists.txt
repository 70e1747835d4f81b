# [regression]: short runs of the paper beds' CI variants and of the reactive cases at 1 rank
# against stored references (tests/data/regression/*.csv, tests/regression/regression.py);
# regenerate with tools/regenerate_regression.py (docs/verification.md, "Regression references")
foreach(name coldflow_ci thermal_ci reactive_feed hot_cellulose)
  add_test(NAME regression_${name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression.py $<TARGET_FILE:pyrobed>
      ${CMAKE_CURRENT_BINARY_DIR}/runs ${name})
  set_tests_properties(regression_${name} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS regression TIMEOUT 120)
endforeach()
# ... and the comparison can fail: the cold bed with the gas viscosity changed by 1e-6 relative
# (71 of its 126 quantities move beyond the tolerance) must exit 1 naming what changed
pyrobed_cli_test(regression_detects_change EXIT 1
  MATCH "coldflow_ci: .* changed: .*tolerance 1e-08.*quantities compared.*[1-9][0-9]* failures"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regression.py $<TARGET_FILE:pyrobed>
  ${CMAKE_CURRENT_BINARY_DIR}/runs_changed coldflow_ci --set gas.viscosity_pa_s=3.5800358e-5)
set_tests_properties(regression_detects_change PROPERTIES LABELS regression TIMEOUT 120)
