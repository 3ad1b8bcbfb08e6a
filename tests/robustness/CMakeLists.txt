# Robustness: bad input and faults must give a clear error (exit 2 / ConfigError), never a crash,
# a hang or a silently wrong result (issue "Campaign integrity").
add_navmc_test(NAME robustness_config_fuzz_test SOURCES config_fuzz_test.cpp
  LABELS robustness LIBS navmc_montecarlo TIMEOUT 120)
# Disk full (issue 14): mounts a 2 MiB tmpfs (root; skipped with the reason otherwise), ~3 s.
add_navmc_test(NAME robustness_disk_full_test SOURCES disk_full_test.cpp
  LABELS "robustness;cli" LIBS navmc_montecarlo TIMEOUT 60)
target_compile_definitions(robustness_disk_full_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(robustness_disk_full_test navmc)
