# Robustness: bad input and faults must give a clear error (exit 2 / ConfigError), never a crash,
# a hang or a silently wrong result (issue "Campaign integrity").
add_navmc_test(NAME robustness_config_fuzz_test SOURCES config_fuzz_test.cpp
  LABELS robustness LIBS navmc_montecarlo TIMEOUT 120)
# Disk full (issue 14): mounts a 2 MiB tmpfs (root; skipped with the reason otherwise), ~3 s.
add_navmc_test(NAME robustness_disk_full_test SOURCES disk_full_test.cpp
  LABELS "robustness;cli" LIBS navmc_montecarlo TIMEOUT 60)
target_compile_definitions(robustness_disk_full_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(robustness_disk_full_test navmc)
# --resume refuses changed input files (SHA-256 per input file, issue 14 item 3): ~2 s.
add_navmc_test(NAME robustness_input_digest_test SOURCES input_digest_test.cpp
  LABELS robustness LIBS navmc_montecarlo TIMEOUT 120)
# Crafted / corrupted results files: in process (runs under ASan) and through `navmc` (cli).
add_executable(robustness_corrupt_file_test corrupt_file_test.cpp)
target_link_libraries(robustness_corrupt_file_test PRIVATE navmc::core navmc_test_support GTest::gtest_main
  navmc_analysis navmc_montecarlo)
target_compile_definitions(robustness_corrupt_file_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(robustness_corrupt_file_test navmc)
add_test(NAME robustness_corrupt_file_test COMMAND robustness_corrupt_file_test --gtest_filter=Library.*)
set_tests_properties(robustness_corrupt_file_test PROPERTIES TIMEOUT 120 LABELS robustness
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
add_test(NAME robustness_corrupt_file_cli_test COMMAND robustness_corrupt_file_test --gtest_filter=Cli.*)
set_tests_properties(robustness_corrupt_file_cli_test PROPERTIES TIMEOUT 120 LABELS "robustness;cli"
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# scripts/test-variants.sh builds a test by a target of the test's name.
add_custom_target(robustness_corrupt_file_cli_test)
add_dependencies(robustness_corrupt_file_cli_test robustness_corrupt_file_test)
# Issue-14 cases met through the command line (spawns navmc): a few seconds.
add_navmc_test(NAME robustness_cli_test SOURCES cli_robustness_test.cpp
  LABELS "robustness;cli" LIBS navmc_montecarlo TIMEOUT 120)
target_compile_definitions(robustness_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(robustness_cli_test navmc)
# Output size estimate and free-space refusal (injected free space): ~3 s.
add_navmc_test(NAME robustness_size_estimate_test SOURCES size_estimate_test.cpp
  LABELS robustness LIBS navmc_montecarlo TIMEOUT 120)
