target_sources(navmc_core PRIVATE philox_stream.cpp)
# sqrt's errno store blocks vectorisation of the Box-Muller kernel; -fno-math-errno changes no
# value (unlike -ffast-math, which is never used).
set_source_files_properties(philox_stream.cpp TARGET_DIRECTORY navmc_core
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
