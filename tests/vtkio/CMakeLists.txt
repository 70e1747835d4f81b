# vtkio: write with pyrobed::vtkio, read back with VTK's own readers (so the tests link VTK).
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

add_executable(test_vtkio
  test_main.cpp
  test_particle_vtk.cpp
  test_grid_vtk.cpp
  test_pvd_series.cpp)
target_link_libraries(test_vtkio PRIVATE pyrobed::vtkio VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML Catch2::Catch2 pyrobed_warnings)
add_test(NAME vtkio_unit COMMAND test_vtkio WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_executable(test_vtkio_mpi ${CMAKE_CURRENT_SOURCE_DIR}/../support/mpi_main.cpp test_vtkio_mpi.cpp)
target_link_libraries(test_vtkio_mpi PRIVATE pyrobed::vtkio VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML MPI::MPI_CXX Catch2::Catch2 pyrobed_warnings)
foreach(np 1 2 3 4)
  add_test(NAME vtkio_mpi_np${np}
    COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
            $<TARGET_FILE:test_vtkio_mpi>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(vtkio_mpi_np${np} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()
