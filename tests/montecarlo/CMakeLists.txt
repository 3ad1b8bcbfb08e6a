# Monte Carlo campaign driver (issue 5).
add_navmc_test(NAME montecarlo_campaign_test SOURCES campaign_test.cpp LIBS navmc_montecarlo TIMEOUT 120)
# The filter_states factor against `[filter] states` (< 1 s).
add_navmc_test(NAME montecarlo_filter_states_factor_test SOURCES filter_states_factor_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
add_navmc_test(NAME montecarlo_runner_test SOURCES runner_test.cpp LIBS navmc_montecarlo TIMEOUT 300)
# Black-box tests of `navmc run` (signals, exit codes): about 15 s.
add_navmc_test(NAME montecarlo_cli_test SOURCES cli_test.cpp LIBS navmc_montecarlo LABELS slow TIMEOUT 180)
target_compile_definitions(montecarlo_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(montecarlo_cli_test navmc)
# GPS-denial window (format 1.2): rule, run engine vs simulator truth, storage (~2 s).
add_navmc_test(NAME montecarlo_denial_window_test SOURCES denial_window_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# Shards, merge and build identity (issue 15 items 2, 4): ~3 s.
add_navmc_test(NAME montecarlo_shard_merge_test SOURCES shard_merge_test.cpp LIBS navmc_montecarlo TIMEOUT 120)
# The plain-shell shard example with the built navmc (montecarlo/cluster/run-shards.sh): ~3 s.
add_navmc_test(NAME montecarlo_cluster_cli_test SOURCES cluster_cli_test.cpp LIBS navmc_montecarlo LABELS cli TIMEOUT 60)
target_compile_definitions(montecarlo_cluster_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(montecarlo_cluster_cli_test navmc)
add_navmc_test(NAME montecarlo_matched_model_test SOURCES matched_model_test.cpp LIBS navmc_montecarlo)
