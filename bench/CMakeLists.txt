# Benchmarks (issue 7): one binary, navmc_bench; select with --benchmark_filter. Not tests:
# nothing here is registered with ctest and no timing is asserted anywhere.
add_executable(navmc_bench
  filter_bench.cpp
  simulation_bench.cpp
  trajectory_bench.cpp
  campaign_bench.cpp
  lincov_bench.cpp)
target_link_libraries(navmc_bench PRIVATE navmc::core TBB::tbb benchmark::benchmark_main
  navmc_options)
# The dense textbook reference lives with the filter tests and exists only when they are built.
if(TARGET navmc_dense_reference)
  target_link_libraries(navmc_bench PRIVATE navmc_dense_reference)
  target_compile_definitions(navmc_bench PRIVATE NAVMC_BENCH_HAVE_DENSE_REFERENCE)
endif()
# Campaign driver (montecarlo/): the campaign benchmark then includes HDF5 writing.
if(TARGET navmc_montecarlo)
  target_link_libraries(navmc_bench PRIVATE navmc_montecarlo)
  target_compile_definitions(navmc_bench PRIVATE NAVMC_BENCH_HAVE_MONTECARLO)
endif()
