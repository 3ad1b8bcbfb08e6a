add_navmc_test(NAME run_consistency_test SOURCES consistency_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_analysis navmc_montecarlo TIMEOUT 600)
add_navmc_test(NAME run_scenario_test SOURCES scenario_test.cpp)
add_navmc_test(NAME run_single_run_test SOURCES single_run_test.cpp LIBS TBB::tbb TIMEOUT 120)
add_navmc_test(NAME run_free_inertial_test SOURCES free_inertial_test.cpp TIMEOUT 120)
add_navmc_test(NAME run_filter_model_test SOURCES filter_model_test.cpp)
add_navmc_test(NAME run_initial_error_test SOURCES initial_error_test.cpp)
add_navmc_test(NAME run_att_error_ned_test SOURCES att_error_ned_test.cpp)
add_navmc_test(NAME run_imu_rate_record_test SOURCES imu_rate_record_test.cpp)
