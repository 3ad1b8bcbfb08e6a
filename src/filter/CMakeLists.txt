target_sources(navmc_core PRIVATE
  augmented_model.cpp
  augmented_range_errors.cpp
  augmented_tc_ekf.cpp
  consistency.cpp
  error_state_core.cpp
  filter_config.cpp
  loosely_coupled_ekf.cpp
  process_model.cpp
  tc_measurement_model.cpp
  tightly_coupled_ekf.cpp)
