add_navmc_test(NAME lincov_model_test SOURCES model_test.cpp)
add_navmc_test(NAME lincov_matched_test SOURCES matched_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_mismatch_test SOURCES mismatch_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
