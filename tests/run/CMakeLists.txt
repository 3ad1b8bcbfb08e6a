add_navmc_test(NAME run_consistency_test SOURCES consistency_test.cpp LABELS consistency LIBS TBB::tbb TIMEOUT 600)
