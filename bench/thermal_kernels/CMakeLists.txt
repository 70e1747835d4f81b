# Micro-benchmark of the heat-transfer kernels (bench/thermal_kernels/main.cpp); built only on
# request: cmake --build build --target bench_thermal_kernels
add_executable(bench_thermal_kernels EXCLUDE_FROM_ALL main.cpp)
target_link_libraries(bench_thermal_kernels PRIVATE pyrobed::thermal pyrobed_warnings)
