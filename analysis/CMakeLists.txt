# analysis layer (issue 6): turns an HDF5 campaign into a report and consistency verdicts.
# Reads only the file, through montecarlo/SCHEMA.md: it links the core (chi-square bands and the
# ensemble tests, units, state layout, record enums) and, from navmc_montecarlo, the results-file
# schema module (montecarlo/results_schema.hpp, shared with the writer), its HDF5 layer
# (montecarlo/h5.hpp), the accumulator's column layout (to read the statistics of a file a killed
# writer left), and the campaign parser and matched-model rule (to re-evaluate the rule for
# format-1.0 files, which do not store it).
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
add_library(navmc_analysis STATIC
  src/statistics.cpp
  src/campaign_file.cpp
  src/denial_window.cpp
  src/file_state.cpp
  src/cell_common.cpp
  src/analysis_window.cpp
  src/cell_stats.cpp
  src/epoch_tests.cpp
  src/accuracy.cpp
  src/state_checks.cpp
  src/credibility_check.cpp
  src/whiteness_check.cpp
  src/outage_stats.cpp
  src/matched_cell.cpp
  src/hard_tests.cpp
  src/cell_analysis.cpp
  src/campaign_check.cpp
  src/report_format.cpp
  src/report_json.cpp
  src/report_figures.cpp
  src/report_markdown.cpp
  src/report_cell_markdown.cpp
  src/report.cpp
  src/lincov_comparison.cpp)
target_include_directories(navmc_analysis PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
# nlohmann/json is header-only and used only inside report_json.cpp: build-only, not exported.
target_link_libraries(navmc_analysis PUBLIC navmc::core PRIVATE navmc_montecarlo $<BUILD_INTERFACE:navmc_options>
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
if(TARGET HDF5::HDF5)
  target_link_libraries(navmc_analysis PUBLIC HDF5::HDF5)
else()
  target_include_directories(navmc_analysis SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(navmc_analysis PUBLIC ${HDF5_C_LIBRARIES})
  target_compile_definitions(navmc_analysis PUBLIC ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
endif()
# The source tree: the last place `navmc analyze` looks for its plotting script (find_plot_script).
target_compile_definitions(navmc_analysis PRIVATE
  NAVMC_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
