# Gas-phase solver tests (fluid::GasSolver): one executable; [mpi] and [verification] cases at
# 1-4 ranks; the Poiseuille convergence study (walls along z, 8 cells across at the coarsest)
# at 1 and 2 ranks, where 3-cell blocks fit.
add_executable(test_fluid
  ../support/mpi_main.cpp
  test_poiseuille.cpp
  test_conservation.cpp
  test_packed_bed.cpp
  test_rank_invariance.cpp
  test_mass_inlet.cpp
  test_bad_input.cpp
  test_energy.cpp
  test_species.cpp)
target_include_directories(test_fluid PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_fluid PRIVATE pyrobed::fluid pyrobed::coupling pyrobed::chemistry Catch2::Catch2
  pyrobed_warnings)

foreach(np 1 2 3 4)
  add_test(NAME fluid_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_fluid> "~[poiseuille]~[plug_flow]")
  set_tests_properties(fluid_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "mpi;fluid" TIMEOUT 300)
endforeach()
foreach(np 1 2)
  add_test(NAME fluid_poiseuille_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_fluid> "[poiseuille]")
  set_tests_properties(fluid_poiseuille_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS "mpi;fluid" TIMEOUT 300)
endforeach()
# The plug-flow tar cracking convergence study (1-D, ~3000 steps: serial; the species step's
# rank invariance is the [species][rank_invariance] case at 1-4 ranks)
add_test(NAME fluid_species_plug_flow_np1
  COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 1
    $<TARGET_FILE:test_fluid> "[plug_flow]")
set_tests_properties(fluid_species_plug_flow_np1 PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS "mpi;fluid" TIMEOUT 300)
