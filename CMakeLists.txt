cmake_minimum_required(VERSION 3.25)
project(pyrobed VERSION 0.1.0 LANGUAGES CXX)

# C++20: designated initializers, std::span, concepts and <numbers> keep kernels short; g++ 12
# (Debian 12) supports all we use.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PYROBED_WERROR "Treat warnings as errors (CI)" OFF)
option(PYROBED_NATIVE "Optimize for the build machine (-march=native)" ON)
option(PYROBED_TESTS "Build the tests" ON)

find_package(MPI REQUIRED COMPONENTS CXX)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(Catch2 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

add_library(pyrobed_warnings INTERFACE)
target_compile_options(pyrobed_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<BOOL:${PYROBED_WERROR}>:-Werror>)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2
# (GCC bug 105329); keep the warning on other compilers.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(pyrobed_warnings INTERFACE -Wno-restrict)
endif()
add_library(pyrobed_opt INTERFACE)
if(PYROBED_NATIVE)
  target_compile_options(pyrobed_opt INTERFACE $<$<CONFIG:Release>:-march=native>)
endif()
# Let the pair-force loop vectorise without changing IEEE results: sqrt without errno, no FP
# traps assumed (branches become selects), '#pragma omp simd' honoured (no OpenMP runtime).
target_compile_options(pyrobed_opt INTERFACE -fno-math-errno -fno-trapping-math -fopenmp-simd)

add_subdirectory(engine/base)
add_subdirectory(engine/particles)
add_subdirectory(engine/thermal)
add_subdirectory(engine/chemistry)
add_subdirectory(engine/contact)
add_subdirectory(engine/coupling)
add_subdirectory(engine/decomposition)
add_subdirectory(engine/grid)
add_subdirectory(engine/fluid)
add_subdirectory(engine/simulation)
# run service (issue 3): each module is optional until it exists
foreach(module checkpoint vtkio insitu monitor service)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(app)
add_subdirectory(bench/thermal_kernels)
add_subdirectory(bench/char_contact)

if(PYROBED_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
