# tests for imu
add_navmc_test(NAME imu_allan_deviation_test SOURCES allan_deviation_test.cpp)
add_navmc_test(NAME imu_error_model_test SOURCES imu_error_model_test.cpp)
add_navmc_test(NAME imu_grade_test SOURCES imu_grade_test.cpp)
add_navmc_test(NAME imu_simulator_test SOURCES imu_simulator_test.cpp)
