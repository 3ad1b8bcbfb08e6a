# The navmc program. Each subcommand lives in its own cmd_*.cpp (see commands.hpp).
add_executable(navmc main.cpp cmd_simulate.cpp cmd_run.cpp cmd_merge.cpp cmd_characterize.cpp cmd_export_rinex.cpp cmd_analyze.cpp
  cmd_lincov.cpp cmd_budget.cpp)
target_link_libraries(navmc PRIVATE navmc::core CLI11::CLI11 fmt::fmt navmc_options)
# Higher layers add themselves here as they exist (montecarlo, analysis).
if(TARGET navmc_montecarlo)
  target_link_libraries(navmc PRIVATE navmc_montecarlo)
endif()
if(TARGET navmc_montecarlo_mpi)
  target_link_libraries(navmc PRIVATE navmc_montecarlo_mpi)
endif()
if(TARGET navmc_analysis)
  target_link_libraries(navmc PRIVATE navmc_analysis)
endif()
target_compile_definitions(navmc PRIVATE NAVMC_BUDGET_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/analysis/plots/budget_plot.py")
