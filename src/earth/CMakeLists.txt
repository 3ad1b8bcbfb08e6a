target_sources(navmc_core PRIVATE earth_model.cpp)
