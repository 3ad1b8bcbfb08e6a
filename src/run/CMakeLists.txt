target_sources(navmc_core PRIVATE scenario.cpp scenario_toml.cpp filter_toml.cpp single_run.cpp recorded_states.cpp run_summary.cpp ensemble_consistency.cpp innovation_whiteness.cpp)

# The built-in scenario is a shipped TOML file embedded at configure time (default_scenario()).
set(NAVMC_BUILTIN_SCENARIO_FILE "${CMAKE_CURRENT_SOURCE_DIR}/../../montecarlo/scenarios/builtin.toml")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${NAVMC_BUILTIN_SCENARIO_FILE}")
file(READ "${NAVMC_BUILTIN_SCENARIO_FILE}" NAVMC_BUILTIN_SCENARIO_TOML)
string(FIND "${NAVMC_BUILTIN_SCENARIO_TOML}" ")navmc_toml\"" _navmc_delim)
if(NOT _navmc_delim EQUAL -1)
  message(FATAL_ERROR "builtin.toml contains the raw-string delimiter of its embedding")
endif()
configure_file(builtin_scenario.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp" @ONLY)
target_sources(navmc_core PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/builtin_scenario.cpp")
