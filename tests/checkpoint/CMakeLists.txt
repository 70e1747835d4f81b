# checkpoint/ tests: [unit] and [mpi] cases in one executable run at 1-4 ranks; the crash test
# ([.crash], hidden by default) runs once at 1 rank and kills a helper writer at random moments.
add_executable(checkpoint_crash_helper crash_helper.cpp)
target_link_libraries(checkpoint_crash_helper PRIVATE pyrobed::checkpoint pyrobed_warnings)

add_executable(test_checkpoint
  ../support/mpi_main.cpp
  test_h5_file.cpp
  test_corruption.cpp
  test_rotation.cpp
  test_failed_write.cpp
  test_crash.cpp
  ckpt_test_support.cpp)
target_include_directories(test_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/tests
  ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_checkpoint PRIVATE
  PYROBED_CRASH_HELPER="$<TARGET_FILE:checkpoint_crash_helper>")
target_link_libraries(test_checkpoint PRIVATE pyrobed::checkpoint pyrobed_hdf5 Catch2::Catch2
  pyrobed_warnings)
add_dependencies(test_checkpoint checkpoint_crash_helper)

# [ranks1]: the disk-full test runs at 1 rank only (asserted in the test)
foreach(np 1 2 3 4)
  set(filter "")
  if(np GREATER 1)
    set(filter "~[ranks1]")
  endif()
  add_test(NAME checkpoint_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_checkpoint> ${filter})
  set_tests_properties(checkpoint_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "mpi;checkpoint" TIMEOUT 120)
endforeach()
add_test(NAME checkpoint_crash COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 1
  $<TARGET_FILE:test_checkpoint> "[.crash]")
set_tests_properties(checkpoint_crash PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS checkpoint TIMEOUT 60)

# The app's exit codes for checkpoints (docs/exit-codes.md): `pyrobed inspect` exits 2 for a
# truncated and for a bit-flipped checkpoint; a run whose final checkpoint fails to write (file
# size limit = disk full) exits 6 naming the newest checkpoint that exists.
add_test(NAME checkpoint_exit_codes
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/exit_codes
    ${PROJECT_SOURCE_DIR}/tests/service/mixing_bed.toml)
set_tests_properties(checkpoint_exit_codes PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS "mpi;checkpoint" TIMEOUT 180)
