# The coupled CFD-DEM step through Simulation, at 1-4 ranks.
add_executable(test_cfd_dem ../support/mpi_main.cpp test_coupled.cpp)
target_include_directories(test_cfd_dem PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_cfd_dem PRIVATE pyrobed::simulation Catch2::Catch2 pyrobed_warnings)
pyrobed_mpi_tests(cfd_dem test_cfd_dem)
