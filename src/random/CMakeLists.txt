target_sources(navmc_core PRIVATE philox_stream.cpp)
