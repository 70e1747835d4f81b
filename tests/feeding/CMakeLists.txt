# Feeders, removal and exit events (docs/feeding.md): the pure feeder logic ([unit]), case-file
# errors ([unit]), and runs at 1-4 ranks ([mpi]): mass flow, blocked port, removal balance, ids
# across rebalances and checkpoints, rank invariance and bitwise continuation.
add_executable(test_feeding ../support/mpi_main.cpp test_feeder.cpp test_feeding_runs.cpp)
target_include_directories(test_feeding PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_feeding PRIVATE pyrobed::service pyrobed::checkpoint
  Catch2::Catch2 pyrobed_warnings)
pyrobed_mpi_tests(feeding test_feeding)
