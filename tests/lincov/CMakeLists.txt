add_navmc_test(NAME lincov_model_test SOURCES model_test.cpp)
add_navmc_test(NAME lincov_matched_test SOURCES matched_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_mismatch_test SOURCES mismatch_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_budget_test SOURCES budget_test.cpp TIMEOUT 120)

# The CLI commands (label cli): --help documents units and outputs; lincov writes its file; budget
# writes its report; a loosely coupled scenario is analysed.
add_test(NAME lincov_cli_help COMMAND $<TARGET_FILE:navmc> lincov --help)
set_tests_properties(lincov_cli_help PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "ned_rms.*runs-equivalent")
add_test(NAME budget_cli_help COMMAND $<TARGET_FILE:navmc> budget --help)
set_tests_properties(budget_cli_help PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "summary.json.*--at-s")
add_test(NAME lincov_cli_run COMMAND $<TARGET_FILE:navmc> lincov "${PROJECT_SOURCE_DIR}/montecarlo/campaigns/ci-consistency.toml"
         --cell "r_scale=1" -o "${CMAKE_CURRENT_BINARY_DIR}/lincov-ci.h5" --runs-equivalent 100 --force)
set_tests_properties(lincov_cli_run PROPERTIES LABELS cli TIMEOUT 60 PASS_REGULAR_EXPRESSION "151 record epochs")
add_test(NAME budget_cli_run COMMAND $<TARGET_FILE:navmc> budget "${PROJECT_SOURCE_DIR}/montecarlo/campaigns/ci-consistency.toml"
         --cell "r_scale=1" -o "${CMAKE_CURRENT_BINARY_DIR}/budget-ci" --at-s 50 --no-plots --force)
set_tests_properties(budget_cli_run PROPERTIES LABELS cli TIMEOUT 60 PASS_REGULAR_EXPRESSION "end of outage 1.*written")
add_test(NAME lincov_cli_loose COMMAND $<TARGET_FILE:navmc> lincov
         "${PROJECT_SOURCE_DIR}/tests/data/lincov-loose.toml" -o "${CMAKE_CURRENT_BINARY_DIR}/loose.h5" --force)
set_tests_properties(lincov_cli_loose PROPERTIES LABELS cli TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "scenario 'lincov-loose', 15 filter states.*written")
add_navmc_test(NAME lincov_campaign_test SOURCES campaign_lincov_test.cpp LABELS consistency
               LIBS navmc_analysis navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_initial_error_test SOURCES initial_error_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_lsq_init_test SOURCES lsq_init_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_loose_test SOURCES loose_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_test(NAME lincov_cli_lsq_no_fix COMMAND $<TARGET_FILE:navmc> lincov
         "${PROJECT_SOURCE_DIR}/tests/data/lincov-lsq-no-fix.toml" -o "${CMAKE_CURRENT_BINARY_DIR}/no-fix.h5" --force)
set_tests_properties(lincov_cli_lsq_no_fix PROPERTIES LABELS cli TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "configuration error: scenario 'lincov-lsq-no-fix': filter.init = .lsq.: no least-squares fix at t = 0")
# A filter with both optional state blocks (scale factors, range errors) is modelled (the matched
# equality is checked in range_error_test.cpp).
add_test(NAME lincov_cli_augmented_states COMMAND $<TARGET_FILE:navmc> lincov
         "${PROJECT_SOURCE_DIR}/tests/data/lincov-augmented-states.toml" -o "${CMAKE_CURRENT_BINARY_DIR}/augmented-states.h5" --force)
set_tests_properties(lincov_cli_augmented_states PROPERTIES LABELS cli TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "scenario 'lincov-augmented-states', 23 filter states.*written")
add_navmc_test(NAME lincov_scale_factor_test SOURCES scale_factor_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
add_navmc_test(NAME lincov_misalignment_test SOURCES misalignment_test.cpp LIBS TBB::tbb navmc_montecarlo TIMEOUT 60)
add_navmc_test(NAME lincov_range_error_test SOURCES range_error_test.cpp LABELS consistency
               LIBS TBB::tbb navmc_montecarlo TIMEOUT 120)
