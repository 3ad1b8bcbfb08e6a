# Core library: earth, attitude, random, trajectory, imu, gnss, ins, filter, run, config.
# Each module folder adds its own sources (no globbing) so modules can be edited independently.
# Private headers (e.g. filter/simd/) stay under src/ and are not installed.
add_library(navmc_core)
add_library(navmc::core ALIAS navmc_core)
target_include_directories(navmc_core PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
  "$<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_compile_features(navmc_core PUBLIC cxx_std_20)
# Eigen aligns its fixed-size vectorisable types (Matrix4d, Vector2d, Quaterniond, ...) to the
# widest vector register of the compilation (-march), which changes the layout of public structs
# such as PositionSolution. One fixed bound, the AVX-512 default, makes the layout the same for
# navmc (whatever its -march) and for every consumer (whatever theirs); see the Eigen manual,
# "Preprocessor directives", EIGEN_MAX_ALIGN_BYTES.
target_compile_definitions(navmc_core PUBLIC EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=64)
# Random123 and toml11 are header-only and used only inside the library's sources (no public
# header includes them), so consumers of the installed library need neither.
target_link_libraries(navmc_core
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE $<BUILD_INTERFACE:navmc_options> $<BUILD_INTERFACE:Random123::Random123>
          $<BUILD_INTERFACE:toml11::toml11>)

foreach(module earth attitude random trajectory imu gnss ins filter run config lincov)
  add_subdirectory(${module})
endforeach()
