cmake_minimum_required(VERSION 3.25)
# C is enabled because FindHDF5 probes the C compiler wrapper.
project(navmc VERSION 0.1.0 LANGUAGES C CXX)
include(GNUInstallDirs)

option(NAVMC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NAVMC_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(NAVMC_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(NAVMC_WERROR "Treat compiler warnings as errors" OFF)
option(NAVMC_ENABLE_SANITIZERS "Build with address and undefined-behaviour sanitizers" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake" /usr/share/cmake/geographiclib)

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(toml11 CONFIG REQUIRED)
find_package(Random123 REQUIRED)

# MPI campaigns (`mpirun -n P navmc run ...`): only montecarlo's navmc_montecarlo_mpi and the app
# see MPI; the core and analysis libraries and the installed package never do.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  option(NAVMC_MPI "Build MPI campaigns (mpirun -n P navmc run)" ON)
else()
  option(NAVMC_MPI "Build MPI campaigns (mpirun -n P navmc run)" OFF)
  message(STATUS "navmc: MPI (C++) not found: NAVMC_MPI is OFF (install libopenmpi-dev openmpi-bin for MPI campaigns)")
endif()
if(NAVMC_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "NAVMC_MPI=ON but no MPI C++ library was found (Debian: libopenmpi-dev openmpi-bin)")
endif()
message(STATUS "navmc: NAVMC_MPI=${NAVMC_MPI}")

# navmc's own build settings (C++ warnings, -Werror, -march=native, sanitizers) live on this
# interface target. Every navmc target links it PRIVATE (libraries through $<BUILD_INTERFACE:>),
# so neither the build-tree targets nor the installed package pass them on: a consumer's build
# gets none of navmc's warnings or -march. What a consumer does need (C++20, the Eigen ABI
# definitions) is a PUBLIC usage requirement of navmc_core (src/CMakeLists.txt).
add_library(navmc_options INTERFACE)
target_compile_options(navmc_options INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${NAVMC_WERROR}>:-Werror>
  $<$<BOOL:${NAVMC_NATIVE}>:-march=native>)
include(NavmcCompilerWorkarounds)
if(NAVMC_ENABLE_SANITIZERS)
  # Any undefined behaviour fails the run (no recovery), so a sanitizer test is pass/fail.
  target_compile_options(navmc_options INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(navmc_options INTERFACE -fsanitize=address,undefined)
endif()

execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  OUTPUT_VARIABLE NAVMC_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT NAVMC_GIT_REVISION)
  set(NAVMC_GIT_REVISION "unknown")
endif()
# Build identity for the results files (see cmake/version.hpp.in): the flags that change the
# floating-point results (build type, CMAKE_CXX_FLAGS, -march=native, sanitizers).
set(NAVMC_BUILD_COMPILER "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" _navmc_build_type)
set(NAVMC_BUILD_FLAGS "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_navmc_build_type}}")
if(NAVMC_NATIVE)
  string(APPEND NAVMC_BUILD_FLAGS " -march=native")
endif()
if(NAVMC_ENABLE_SANITIZERS)
  string(APPEND NAVMC_BUILD_FLAGS " -fsanitize=address,undefined")
endif()
string(REGEX REPLACE " +" " " NAVMC_BUILD_FLAGS "${NAVMC_BUILD_FLAGS}")
string(STRIP "${NAVMC_BUILD_FLAGS}" NAVMC_BUILD_FLAGS)
string(REPLACE "\"" "\\\"" NAVMC_BUILD_FLAGS "${NAVMC_BUILD_FLAGS}")
if(NAVMC_NATIVE)
  set(NAVMC_BUILD_NATIVE true)
else()
  set(NAVMC_BUILD_NATIVE false)
endif()
configure_file(cmake/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/generated/navmc/version.hpp" @ONLY)

add_subdirectory(src)
add_subdirectory(montecarlo)
add_subdirectory(analysis)
add_subdirectory(app)
# `cmake --install`: the navmc program, public headers, the three libraries and the CMake package
# (find_package(navmc CONFIG) -> navmc::core, navmc::montecarlo, navmc::analysis).
include(NavmcInstall)

if(NAVMC_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  find_package(GeographicLib REQUIRED)
  add_subdirectory(tests)
endif()

if(NAVMC_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
