target_sources(navmc_core PRIVATE scenario.cpp scenario_toml.cpp single_run.cpp run_summary.cpp ensemble_consistency.cpp innovation_whiteness.cpp)
