# Feeders, removal and exit events (docs/feeding.md): the pure feeder logic ([unit]), case-file
# errors ([unit]), and runs at 1-4 ranks ([mpi]): mass flow, blocked port, removal balance, ids
# across rebalances and checkpoints, rank invariance and bitwise continuation.
add_executable(test_feeding ../support/mpi_main.cpp test_feeder.cpp test_feeding_runs.cpp
  test_dense_bed.cpp)
target_include_directories(test_feeding PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_feeding PRIVATE pyrobed::service pyrobed::checkpoint
  Catch2::Catch2 pyrobed_warnings)
pyrobed_mpi_tests(feeding test_feeding)

# Exit events end to end: pyrobed run / resume of the fed small bed, K = 0 and 1 analysis ranks.
add_test(NAME feeding_exits_run
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/exits_run.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/exits_run
    ${PROJECT_SOURCE_DIR}/cases/verify/small_bed_feed.toml)
set_tests_properties(feeding_exits_run PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
