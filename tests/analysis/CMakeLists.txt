add_navmc_test(NAME analysis_statistics_test SOURCES statistics_test.cpp LIBS navmc_analysis TIMEOUT 60)
# The reader against the schema: a writer's file with one thing broken at a time (~2 s).
add_navmc_test(NAME analysis_campaign_file_test SOURCES campaign_file_test.cpp
               LIBS navmc_analysis navmc_montecarlo TIMEOUT 60)

# Campaign-level consistency (label `consistency`): `navmc run` the matched-model campaign of
# montecarlo/campaigns/ci-consistency.toml (cells r_scale=1 and r_scale=0.5, 100 runs each), then
#  - `navmc check` on the matched cell must exit 0;
#  - `navmc check --all` on the overconfident cell (filter R halved) must exit 3 naming a test;
#  - `navmc analyze` must write the report.
if(TARGET navmc)
  set(_h5 "${CMAKE_CURRENT_BINARY_DIR}/consistency-ci.h5")
  set(_expect "${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake")
  add_test(NAME analysis_consistency_campaign
    COMMAND $<TARGET_FILE:navmc> run "${PROJECT_SOURCE_DIR}/montecarlo/campaigns/ci-consistency.toml"
            -o "${_h5}" --force --quiet)
  set_tests_properties(analysis_consistency_campaign PROPERTIES
    LABELS consistency TIMEOUT 240 FIXTURES_SETUP analysis_consistency_h5)
  add_test(NAME analysis_check_matched_passes
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5};--cell;r_scale=1"
            -DEXPECT=0 "-DMATCH=PASS +r_scale=1" -P "${_expect}")
  add_test(NAME analysis_check_overconfident_fails
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5};--cell;r_scale=0.5;--all"
            -DEXPECT=3 "-DMATCH=FAIL +r_scale=0.5.*(ANEES|NEES|NIS)[^\n]*optimistic" -P "${_expect}")
  add_test(NAME analysis_check_skips_mismatched
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5}"
            -DEXPECT=0 "-DMATCH=SKIP +r_scale=0.5: not matched: r_scale = 0.5" -P "${_expect}")
  add_test(NAME analysis_analyze_report
    COMMAND $<TARGET_FILE:navmc> analyze "${_h5}" -o "${CMAKE_CURRENT_BINARY_DIR}/consistency-report" --force)
  set_tests_properties(analysis_check_matched_passes analysis_check_overconfident_fails
    analysis_check_skips_mismatched analysis_analyze_report PROPERTIES
    LABELS consistency TIMEOUT 120 FIXTURES_REQUIRED analysis_consistency_h5)
endif()

# GPS-epoch innovation whiteness: tracker bookkeeping, matched passes, correlated errors fail (~5 s).
add_navmc_test(NAME analysis_gps_whiteness_test SOURCES gps_whiteness_test.cpp LIBS navmc_analysis TIMEOUT 60)

# `navmc analyze` peak RSS far below the uncompressed histories of a fabricated ~490 MB file.
if(TARGET navmc)
  add_navmc_test(NAME analysis_streaming_memory_test SOURCES streaming_memory_test.cpp
                 LIBS navmc_montecarlo TIMEOUT 120)
  target_compile_definitions(analysis_streaming_memory_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
  add_dependencies(analysis_streaming_memory_test navmc)
endif()

# Format 1.1: showcase truth/estimate histories, GPS-epoch whiteness sums, matched_model; 1.0 files still read (~3 s).
add_navmc_test(NAME analysis_format_1_1_test SOURCES format_1_1_test.cpp LIBS navmc_analysis navmc_montecarlo TIMEOUT 60)

# Verdicts of `navmc analyze` / `navmc check` on a killed campaign, diverged runs, a NaN statistic,
# format-1.0 files; exit codes, help text, summary.json keys (~40 s, runs navmc as a child).
if(TARGET navmc)
  find_package(nlohmann_json 3.10 CONFIG REQUIRED)
  add_navmc_test(NAME analysis_verdict_test SOURCES verdict_test.cpp LABELS consistency
                 LIBS navmc_montecarlo nlohmann_json::nlohmann_json TIMEOUT 300)
  target_compile_definitions(analysis_verdict_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
  add_dependencies(analysis_verdict_test navmc)
endif()

# The one Python launcher of `navmc analyze` and `navmc characterize` (~3 s).
if(TARGET navmc)
  add_navmc_test(NAME analysis_python_script_test SOURCES python_script_test.cpp)
  target_compile_definitions(analysis_python_script_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
  add_dependencies(analysis_python_script_test navmc)
endif()
# Format 1.2: the cell's GPS-denial window from its runs, the schedule fallback of older files (~1 s).
add_navmc_test(NAME analysis_format_1_2_test SOURCES format_1_2_test.cpp LIBS navmc_analysis navmc_montecarlo TIMEOUT 60)
# Issue 18 defect 1: a jamming cell has the loss-of-lock window and is analysed like an outage (~1 s).
add_navmc_test(NAME analysis_jamming_denial_test SOURCES jamming_denial_test.cpp LIBS navmc_analysis navmc_montecarlo TIMEOUT 60)
# The analysis window (--from-s): ANEES over the window by hand, a transient that fails and a steady
# state that passes, too-short windows without a verdict, bad windows (~10 s: two 30-run campaigns).
add_navmc_test(NAME analysis_window_test SOURCES analysis_window_test.cpp LIBS navmc_analysis navmc_montecarlo TIMEOUT 120)
# The NED small-angle attitude error in the file and the accuracy table; files without it (~2 s).
add_navmc_test(NAME analysis_att_error_ned_file_test SOURCES att_error_ned_file_test.cpp
               LIBS navmc_analysis navmc_montecarlo TIMEOUT 60)
# `navmc analyze/check --from-s` as a user runs them: the window in report.md and summary.json, the
# check verdict over the window, exit 2 for bad windows (~5 s; spawns navmc: label cli).
if(TARGET navmc)
  add_navmc_test(NAME analysis_window_cli_test SOURCES analysis_window_cli_test.cpp LABELS cli
                 LIBS navmc_montecarlo nlohmann_json::nlohmann_json TIMEOUT 120)
  target_compile_definitions(analysis_window_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
  add_dependencies(analysis_window_cli_test navmc)
endif()

# Issue 16 "must show" (label `consistency`; `cli`: spawns navmc): two paired campaigns of 40 runs
# per cell whose `navmc check --all` verdicts show an unmodelled truth term and its cure. Bands
# come from the run count inside `navmc check`; the campaign files state them.
#  - realistic-gps-consistency.toml: the built-in scenario's GPS errors; the 17-state cell
#    (filter_states=none) must fail ANEES as optimistic, the range-error cell must pass every
#    hard test, and without --all the matched-model rule must test the range-error cell and skip
#    the 17-state one (~10 s);
#  - scale-factor-consistency.toml: truth scale factors (matched-mems-scale-factor grade); the
#    17-state cell must fail, the scale-factor cell must pass every hard test (~6 s; 15 of them
#    since the cell records its 23 states: block NEES of both scale-factor blocks too);
#  - misalignment-consistency.toml: tactical truth without g-sensitivity and quantization
#    (tactical-no-gsens-quant grade); the scale-factor + range-error cell must fail (ANEES
#    optimistic: the truth misalignments are unmodelled), the cell with misalignment states must
#    pass all 17 hard tests of its 35 recorded states (~10 s on 2 cores).
if(TARGET navmc)
  set(_expect "${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake")
  foreach(_c realistic-gps scale-factor)
    set(_h5_${_c} "${CMAKE_CURRENT_BINARY_DIR}/${_c}-consistency.h5")
    add_test(NAME analysis_${_c}_consistency_campaign
      COMMAND $<TARGET_FILE:navmc> run "${PROJECT_SOURCE_DIR}/montecarlo/campaigns/${_c}-consistency.toml"
              -o "${_h5_${_c}}" --force --quiet)
    set_tests_properties(analysis_${_c}_consistency_campaign PROPERTIES
      LABELS "consistency;cli" TIMEOUT 240 FIXTURES_SETUP analysis_${_c}_h5)
    add_test(NAME analysis_${_c}_17_state_fails
      COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_${_c}};--cell;filter_states=none;--all"
              -DEXPECT=3 "-DMATCH=FAIL +filter_states=none: [^\n]*\n[^\n]*ANEES[^\n]*optimistic" -P "${_expect}")
    set_tests_properties(analysis_${_c}_17_state_fails PROPERTIES
      LABELS "consistency;cli" TIMEOUT 120 FIXTURES_REQUIRED analysis_${_c}_h5)
  endforeach()
  add_test(NAME analysis_realistic-gps_range_errors_pass
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_realistic-gps};--cell;filter_states=range_errors;--all"
            -DEXPECT=0 "-DMATCH=PASS +filter_states=range_errors: 13 hard tests consistent" -P "${_expect}")
  add_test(NAME analysis_realistic-gps_matched_rule
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_realistic-gps}"
            -DEXPECT=0 "-DMATCH=SKIP +filter_states=none: not matched.*PASS +filter_states=range_errors: 13 hard tests consistent"
            -P "${_expect}")
  add_test(NAME analysis_scale-factor_sf_states_pass
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_scale-factor};--cell;filter_states=scale_factors;--all"
            -DEXPECT=0 "-DMATCH=PASS +filter_states=scale_factors: 15 hard tests consistent" -P "${_expect}")
  set_tests_properties(analysis_realistic-gps_range_errors_pass analysis_realistic-gps_matched_rule
    PROPERTIES LABELS "consistency;cli" TIMEOUT 120 FIXTURES_REQUIRED analysis_realistic-gps_h5)
  set_tests_properties(analysis_scale-factor_sf_states_pass
    PROPERTIES LABELS "consistency;cli" TIMEOUT 120 FIXTURES_REQUIRED analysis_scale-factor_h5)
  set(_h5_mis "${CMAKE_CURRENT_BINARY_DIR}/misalignment-consistency.h5")
  add_test(NAME analysis_misalignment_consistency_campaign
    COMMAND $<TARGET_FILE:navmc> run "${PROJECT_SOURCE_DIR}/montecarlo/campaigns/misalignment-consistency.toml"
            -o "${_h5_mis}" --force --quiet)
  set_tests_properties(analysis_misalignment_consistency_campaign PROPERTIES
    LABELS "consistency;cli" TIMEOUT 240 FIXTURES_SETUP analysis_misalignment_h5)
  add_test(NAME analysis_misalignment_without_states_fails
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_mis};--cell;filter_states=scale_factors+range_errors;--all"
            -DEXPECT=3 "-DMATCH=FAIL +filter_states=scale_factors\\+range_errors: [^\n]*\n[^\n]*ANEES[^\n]*optimistic" -P "${_expect}")
  add_test(NAME analysis_misalignment_states_pass
    COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:navmc>;check;${_h5_mis};--cell;filter_states=scale_factors+misalignments+range_errors;--all"
            -DEXPECT=0 "-DMATCH=PASS +filter_states=scale_factors\\+misalignments\\+range_errors: 17 hard tests consistent" -P "${_expect}")
  set_tests_properties(analysis_misalignment_without_states_fails analysis_misalignment_states_pass
    PROPERTIES LABELS "consistency;cli" TIMEOUT 120 FIXTURES_REQUIRED analysis_misalignment_h5)
endif()
