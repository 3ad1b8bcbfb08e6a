# tests for filter

# Dense textbook reference filter, also linked by the benchmark suite.
add_library(navmc_dense_reference STATIC dense_reference_filter.cpp)
target_include_directories(navmc_dense_reference PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(navmc_dense_reference PUBLIC navmc::core PRIVATE navmc_options)

add_navmc_test(NAME filter_process_model_test SOURCES process_model_test.cpp
  LIBS navmc_dense_reference)
add_navmc_test(NAME filter_tc_measurement_model_test SOURCES tc_measurement_model_test.cpp)
add_navmc_test(NAME filter_tc_filter_test SOURCES tc_filter_test.cpp LIBS navmc_dense_reference)
add_navmc_test(NAME filter_consistency_test SOURCES consistency_test.cpp)
add_navmc_test(NAME filter_no_alloc_test SOURCES no_alloc_test.cpp)
# The private packet header family (src/filter/simd/) of the backend this build compiles.
add_navmc_test(NAME filter_packet8_test SOURCES packet8_test.cpp)
target_include_directories(filter_packet8_test PRIVATE "${PROJECT_SOURCE_DIR}/src/filter")
add_navmc_test(NAME filter_layout_test SOURCES layout_test.cpp)
add_navmc_test(NAME filter_augmented_test SOURCES augmented_filter_test.cpp LIBS navmc_dense_reference)
