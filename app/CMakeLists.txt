add_executable(pyrobed main.cpp submit.cpp)
target_include_directories(pyrobed PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(pyrobed PRIVATE PYROBED_VERSION="${PROJECT_VERSION}"
  PYROBED_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
target_link_libraries(pyrobed PRIVATE pyrobed::service pyrobed::checkpoint pyrobed::monitor pyrobed::slurm
  CLI11::CLI11 pyrobed_warnings)
