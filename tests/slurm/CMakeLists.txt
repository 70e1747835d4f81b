# Cluster runs with Slurm (docs/cluster.md): the job script's text and chain logic (unit, no
# Slurm needed) and the chain, cancel, bad-key and sweep tests on a real local Slurm (label
# slurm; skipped with exit 77 when Slurm is not installed: deploy/install-deps.sh --slurm).
add_executable(test_slurm_script test_slurm_script.cpp)
target_link_libraries(test_slurm_script PRIVATE pyrobed::slurm pyrobed::monitor Catch2::Catch2
  pyrobed_warnings)
add_test(NAME slurm_script_unit COMMAND test_slurm_script "[unit]")

add_test(NAME slurm_chain
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm_chain.py $<TARGET_FILE:pyrobed>
    ${PROJECT_SOURCE_DIR}/deploy/slurm/test/local-slurm ${MPIEXEC_EXECUTABLE}
    ${PROJECT_SOURCE_DIR}/tests/service/mixing_bed.toml ${CMAKE_CURRENT_BINARY_DIR}/slurm_chain)
set_tests_properties(slurm_chain PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS slurm
  TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL ON)
