# add_navmc_test(NAME name SOURCES a.cpp ... [LABELS l ...] [LIBS ...])
function(add_navmc_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE navmc::core navmc_test_support GTest::gtest_main ${T_LIBS})
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(T_LABELS)
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

add_library(navmc_test_support INTERFACE)
target_include_directories(navmc_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(navmc_test_support INTERFACE NAVMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(navmc_test_support INTERFACE navmc_options)

foreach(module earth attitude random config trajectory imu gnss ins filter run lincov montecarlo analysis robustness install)
  add_subdirectory(${module})
endforeach()

# scripts/test-variants.sh builds the executables of a subset of the tests (NAVMC_TEST_SUBSET: a
# list of test names, each also its executable's target) as one target, so that make compiles
# them in parallel.
set(NAVMC_TEST_SUBSET "" CACHE STRING "Tests whose executables target navmc_test_subset builds")
if(NAVMC_TEST_SUBSET)
  add_custom_target(navmc_test_subset)
  add_dependencies(navmc_test_subset ${NAVMC_TEST_SUBSET})
endif()
