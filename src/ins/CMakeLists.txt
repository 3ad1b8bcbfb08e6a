target_sources(navmc_core PRIVATE strapdown.cpp)
