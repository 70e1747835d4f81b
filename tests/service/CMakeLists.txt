# The tests read VTK files back with VTK's own readers.
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
add_executable(test_service ../support/mpi_main.cpp test_checkpoint_resume.cpp test_run_vtk.cpp
  test_legacy_checkpoint.cpp test_record_fields.cpp)
target_include_directories(test_service PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_service PRIVATE pyrobed::service pyrobed::checkpoint pyrobed::insitu
  VTK::CommonCore
  VTK::CommonDataModel VTK::IOXML Catch2::Catch2 pyrobed_warnings)
target_compile_definitions(test_service PRIVATE PYROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pyrobed_mpi_tests(service test_service)

# Bitwise continuation through the command line (run k + resume vs one run), and resume on
# another rank count; world sizes with K = 0, 1, 2 analysis ranks.
foreach(cfg "1;0" "2;0" "3;1" "4;2")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME continuation_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/continuation_np${np}_k${k}
      ${CMAKE_CURRENT_SOURCE_DIR}/mixing_bed.toml)
  set_tests_properties(continuation_np${np}_k${k} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS mpi)
endforeach()

# A split where pairs across the periodic boundary have springs on both sides (each particle
# owned, the other its periodic image, on one rank): every instance must get back its own spring
# (engine/contact/contact_history.hpp); before, this split differed in the last bit.
add_test(NAME continuation_periodic_images_np2_k0
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} 2 0 ${CMAKE_CURRENT_BINARY_DIR}/continuation_periodic_images
    ${CMAKE_CURRENT_SOURCE_DIR}/mixing_bed.toml split=15973,16000 steps=16300)
set_tests_properties(continuation_periodic_images_np2_k0 PROPERTIES
  ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)

# SIGUSR1 and --max-hours stop with a checkpoint (exit 5); a damaged newest checkpoint is skipped.
foreach(cfg "2;0" "3;1")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME stop_and_resume_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stop_and_resume.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/stop_np${np}_k${k}
      ${CMAKE_CURRENT_SOURCE_DIR}/mixing_bed.toml)
  set_tests_properties(stop_and_resume_np${np}_k${k} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS mpi)
endforeach()

# SIGKILL at random moments (1 process, mpirun -np 2, -np 3 with 1 analysis rank): every
# checkpoint with its final name verifies and the run resumes from the newest one; a truncated
# newest checkpoint is skipped; a run killed before any checkpoint is refused with exit 2.
add_test(NAME crash_resume
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/crash_resume.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/crash_resume
    ${CMAKE_CURRENT_SOURCE_DIR}/mixing_bed.toml 24 1)
set_tests_properties(crash_resume PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)

# The same for a coupled CFD-DEM bed (gas state and per-particle coupling fields in checkpoints).
foreach(cfg "1;0" "3;1")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME continuation_gas_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/continuation_gas_np${np}_k${k}
      ${PROJECT_SOURCE_DIR}/cases/verify/small_bed.toml)
  set_tests_properties(continuation_gas_np${np}_k${k} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS mpi)
endforeach()
# ... with cut planes that move while the gas is on (at step 503 at 2 simulation ranks): split
# before the move (the resumed run moves at the same step) and after it (the checkpoint holds the
# moved cuts; the resumed run rebuilds the same gas layout)
foreach(split 250,350 520,560)
  string(REPLACE "," "_" tag ${split})
  add_test(NAME continuation_gas_rebalance_np3_k1_s${tag}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} 3 1 ${CMAKE_CURRENT_BINARY_DIR}/continuation_gas_rebalance_s${tag}
      ${PROJECT_SOURCE_DIR}/cases/verify/small_bed.toml parallel.rebalance_threshold=1.01
      parallel.rebalance_check_every=1 split=${split})
  set_tests_properties(continuation_gas_rebalance_np3_k1_s${tag} PROPERTIES
    ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()

# A numerical failure found on one simulation rank only (test-only fault injection: an overfilled
# gas cell on the last simulation rank at DEM step 20) ends the job with exit 3 and a verified
# emergency checkpoint on every launcher, never a hang (docs/long-runs.md, "Failures").
foreach(cfg "1;0" "2;0" "3;0" "3;1")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME agreed_failure_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/agreed_failure.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/agreed_failure_np${np}_k${k}
      ${PROJECT_SOURCE_DIR}/cases/verify/small_bed.toml 20 120)
  set_tests_properties(agreed_failure_np${np}_k${k} PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
    LABELS mpi TIMEOUT 180)
endforeach()

# Thermal records end to end: temperature_profile and heat_rates bitwise equal for K = 0 and 1,
# against the final checkpoint, VTK temperature arrays, the monitor's T_p line.
add_test(NAME thermal_records
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/thermal_records.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/thermal_records
    ${CMAKE_CURRENT_SOURCE_DIR}/thermal_bed.toml)
set_tests_properties(thermal_records PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
# ... and the thermal bed's continuation: temperature_profile (exact min/max) and heat_rates
# continue bitwise across a checkpoint taken mid-window
foreach(cfg "1;0" "3;1")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME continuation_thermal_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/continuation_thermal_np${np}_k${k}
      ${CMAKE_CURRENT_SOURCE_DIR}/thermal_bed.toml)
  set_tests_properties(continuation_thermal_np${np}_k${k} PROPERTIES
    ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()

# The thermal CFD-DEM bed (thermal gas, convection, contact and gas-lens conduction): bitwise
# continuation with the gas temperature, the particles' temperatures and heat rates
foreach(cfg "1;0" "3;1")
  list(GET cfg 0 np)
  list(GET cfg 1 k)
  add_test(NAME continuation_thermal_gas_np${np}_k${k}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
      ${MPIEXEC_EXECUTABLE} ${np} ${k} ${CMAKE_CURRENT_BINARY_DIR}/continuation_thermal_gas_np${np}_k${k}
      ${PROJECT_SOURCE_DIR}/cases/verify/small_bed_thermal.toml)
  set_tests_properties(continuation_thermal_gas_np${np}_k${k} PROPERTIES
    ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi)
endforeach()

# The thermal CFD-DEM bed with the gas species (tar- and gas-laden N2 at the inlet): Y_tar and
# Y_gas continue bitwise across a checkpoint, through a rebalance that moves the gas blocks
# (GasPhase::take_state), and resume on another rank count
add_test(NAME continuation_species_np3_k1
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} 3 1 ${CMAKE_CURRENT_BINARY_DIR}/continuation_species_np3_k1
    ${PROJECT_SOURCE_DIR}/cases/verify/small_bed_thermal.toml gas.species=n2_tar_gas
    gas.diffusivity_m2_s=1.65e-5 gas.diffusivity_reference_temperature_k=298.2
    gas.diffusivity_temperature_exponent=1.75 gas.z_lo_tar_mass_fraction=0.05
    gas.z_lo_gas_mass_fraction=0.02 gas.species_properties.tar.molar_mass_kg_kmol=100.0
    gas.species_properties.tar.heat_capacity_j_kg_k=2500.0
    gas.species_properties.tar.viscosity_pa_s=3.0e-5
    gas.species_properties.tar.conductivity_w_m_k=0.0258
    gas.species_properties.gas.molar_mass_kg_kmol=30.0
    gas.species_properties.gas.heat_capacity_j_kg_k=1100.0
    gas.species_properties.gas.viscosity_pa_s=3.0e-5
    gas.species_properties.gas.conductivity_w_m_k=0.0258 parallel.rebalance_threshold=1.01
    parallel.rebalance_check_every=1 split=250,350)
set_tests_properties(continuation_species_np3_k1 PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS mpi TIMEOUT 300)
# the reactive demo with feeding (773 K cellulose fed from t = 0 at 1 g/s, ~30 particles that
# react at once), removal, shrinkage and tar cracking: bitwise across a checkpoint and a
# rebalance, and to round-off on another rank count (the settled sand in dense contact grows
# the reordered sums to 7.9e-12 in v after 100 steps: other_bound=1e-10, continuation.py)
add_test(NAME continuation_pyrolysis_np3_k1
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/continuation.py $<TARGET_FILE:pyrobed>
    ${MPIEXEC_EXECUTABLE} 3 1 ${CMAKE_CURRENT_BINARY_DIR}/continuation_pyrolysis_np3_k1
    ${PROJECT_SOURCE_DIR}/cases/demo/demo.toml feeders[0].start_time_s=0.0
    feeders[0].temperature_k=773.0 feeders[0].mass_flow_kg_s=1e-3
    parallel.rebalance_threshold=1.001 parallel.rebalance_check_every=1 other_bound=1e-10)
set_tests_properties(continuation_pyrolysis_np3_k1 PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}"
  LABELS mpi TIMEOUT 300)

# A checkpoint written at P ranks resumed at P' != P (2 -> 3, 3 -> 2, 1 -> 4, 4 -> 1): the state
# after 200 more steps equals the uninterrupted run's to what the rank count does by round-off
# (1e-11 relative for the coupled gas bed; 1e-9, and 1e-8 for contact forces, for the reactive
# demo bed in dense contact, with feeding from t = 0: 773 K cellulose fed at 1 g/s into the hot
# sand; the argument in tests/service/resume_other_ranks.py)
foreach(pair 2:3 3:2 1:4 4:1)
  string(REPLACE ":" "_to_np" tag ${pair})
  add_test(NAME resume_other_ranks_gas_np${tag}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume_other_ranks.py
      $<TARGET_FILE:pyrobed> ${MPIEXEC_EXECUTABLE}
      ${CMAKE_CURRENT_BINARY_DIR}/resume_other_ranks_gas_np${tag}
      ${PROJECT_SOURCE_DIR}/cases/verify/small_bed.toml ${pair})
  add_test(NAME resume_other_ranks_reacting_np${tag}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume_other_ranks.py
      $<TARGET_FILE:pyrobed> ${MPIEXEC_EXECUTABLE}
      ${CMAKE_CURRENT_BINARY_DIR}/resume_other_ranks_reacting_np${tag}
      ${PROJECT_SOURCE_DIR}/cases/demo/demo.toml ${pair} feeders[0].start_time_s=0.0
      feeders[0].temperature_k=773.0 feeders[0].mass_flow_kg_s=1e-3 bound=1e-9
      contact_bound=1e-8)
  set_tests_properties(resume_other_ranks_gas_np${tag} resume_other_ranks_reacting_np${tag}
    PROPERTIES ENVIRONMENT "${PYROBED_MPI_ENV}" LABELS mpi TIMEOUT 300)
endforeach()
# ... and the comparison can fail: one grain's velocity in the step-200 checkpoint changed by
# 1e-6 relative before the resume gives ~7e-8 in the velocities at step 400
pyrobed_cli_test(resume_other_ranks_detects_change EXIT 1
  MATCH "1 -> 2: particles/velocity: relative difference [0-9.e-]+ above 1e-11"
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/resume_other_ranks.py
  $<TARGET_FILE:pyrobed> ${MPIEXEC_EXECUTABLE}
  ${CMAKE_CURRENT_BINARY_DIR}/resume_other_ranks_detects_change
  ${PROJECT_SOURCE_DIR}/cases/verify/small_bed.toml 1:2 perturb=1e-6)
set_tests_properties(resume_other_ranks_detects_change PROPERTIES LABELS mpi TIMEOUT 300)
