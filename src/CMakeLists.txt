# Core library: earth, attitude, random, trajectory, imu, gnss, ins, filter, run, config.
# Each module folder adds its own sources (no globbing) so modules can be edited independently.
add_library(navmc_core)
add_library(navmc::core ALIAS navmc_core)
target_include_directories(navmc_core PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
  "$<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>")
target_link_libraries(navmc_core
  PUBLIC Eigen3::Eigen fmt::fmt navmc_options
  PRIVATE Random123::Random123 toml11::toml11)
# Random123 appears in one public header (random/philox_stream.hpp).
target_link_libraries(navmc_core PUBLIC Random123::Random123)

foreach(module earth attitude random trajectory imu gnss ins filter run config)
  add_subdirectory(${module})
endforeach()
