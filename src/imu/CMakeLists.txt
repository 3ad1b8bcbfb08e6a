target_sources(navmc_core PRIVATE
  allan_deviation.cpp
  imu_error_model.cpp
  imu_linear_model.cpp
  imu_grade.cpp
  imu_grade_catalogue.cpp
  imu_simulator.cpp
  static_log_reader.cpp
  characterize_allan.cpp
  characterize.cpp
  characterize_report.cpp)
