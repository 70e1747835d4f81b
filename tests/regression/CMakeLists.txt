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
