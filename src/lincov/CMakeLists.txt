target_sources(navmc_core PRIVATE nominal.cpp truth_description.cpp lincov_pass.cpp range_states.cpp ned.cpp sampling_band.cpp budget.cpp initial_condition.cpp)
