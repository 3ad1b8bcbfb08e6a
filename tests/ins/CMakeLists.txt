# tests for ins
add_navmc_test(NAME ins_strapdown_test SOURCES strapdown_test.cpp)
add_navmc_test(NAME ins_schuler_test SOURCES schuler_test.cpp LABELS slow)
add_navmc_test(NAME ins_profile_test SOURCES ins_profile_test.cpp LABELS slow)
add_navmc_test(NAME ins_long_flight_test SOURCES ins_long_flight_test.cpp LABELS slow)
