target_sources(navmc_core PRIVATE
  trajectory.cpp
  segment_trajectory.cpp
  segment_trajectory_toml.cpp
  stationary_trajectory.cpp
  profile_import.cpp)
