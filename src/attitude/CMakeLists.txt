target_sources(navmc_core PRIVATE rotation.cpp)
