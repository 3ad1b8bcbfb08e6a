add_navmc_test(NAME earth_model_test SOURCES earth_model_test.cpp)
target_include_directories(earth_model_test PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(earth_model_test PRIVATE ${GeographicLib_LIBRARIES})
