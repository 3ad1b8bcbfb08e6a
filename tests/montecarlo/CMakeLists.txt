# Monte Carlo campaign driver (issue 5).
add_navmc_test(NAME montecarlo_campaign_test SOURCES campaign_test.cpp LIBS navmc_montecarlo TIMEOUT 120)
# The filter_states factor against `[filter] states` (< 1 s).
add_navmc_test(NAME montecarlo_filter_states_factor_test SOURCES filter_states_factor_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# The imu_grade factor keeps the base scenario's explicit [filter] keys (< 1 s).
add_navmc_test(NAME montecarlo_imu_grade_factor_test SOURCES imu_grade_factor_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# The run summary table against the file it summarises (~1 s).
add_navmc_test(NAME montecarlo_summary_table_test SOURCES summary_table_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
add_navmc_test(NAME montecarlo_runner_test SOURCES runner_test.cpp LIBS navmc_montecarlo TIMEOUT 300)
# Black-box tests of `navmc run` (signals, exit codes): about 15 s idle, 90-110 s under load.
add_navmc_test(NAME montecarlo_cli_test SOURCES cli_test.cpp LIBS navmc_montecarlo LABELS slow TIMEOUT 180)
target_compile_definitions(montecarlo_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(montecarlo_cli_test navmc)
# The two resume-equals-uninterrupted cases (the reference campaign and two interrupted ones, most
# of its time) as a second ctest entry, so the halves run at once and each stays far from its
# timeout; every case still runs, with its own temporary directory (per process).
set_tests_properties(montecarlo_cli_test PROPERTIES
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR};GTEST_FILTER=-*CompletesIdentically")
add_test(NAME montecarlo_cli_resume_test COMMAND montecarlo_cli_test --gtest_filter=*CompletesIdentically)
set_tests_properties(montecarlo_cli_resume_test PROPERTIES LABELS slow TIMEOUT 180
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# GPS-denial window (format 1.2): rule, run engine vs simulator truth, storage (~2 s).
add_navmc_test(NAME montecarlo_denial_window_test SOURCES denial_window_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# Shards, merge and build identity (issue 15 items 2, 4): ~3 s.
add_navmc_test(NAME montecarlo_shard_merge_test SOURCES shard_merge_test.cpp LIBS navmc_montecarlo TIMEOUT 120)
# The plain-shell shard example with the built navmc (montecarlo/cluster/run-shards.sh): ~3 s.
add_navmc_test(NAME montecarlo_cluster_cli_test SOURCES cluster_cli_test.cpp LIBS navmc_montecarlo LABELS cli TIMEOUT 60)
target_compile_definitions(montecarlo_cluster_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>")
add_dependencies(montecarlo_cluster_cli_test navmc)
add_navmc_test(NAME montecarlo_matched_model_test SOURCES matched_model_test.cpp LIBS navmc_montecarlo)
# The writer's own chunk encoding against HDF5's pipeline, chunk by chunk (issue 15 §1): ~1 s.
add_navmc_test(NAME montecarlo_writer_chunks_test SOURCES writer_chunks_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# RunResult messages of MPI campaigns (run_result_codec): bitwise round trip (< 1 s).
add_navmc_test(NAME montecarlo_run_result_codec_test SOURCES run_result_codec_test.cpp LIBS navmc_montecarlo TIMEOUT 60)
# `mpirun -n 2 navmc run` equals the single-process file; a killed rank + --resume; --shard
# refused; ranks reading different campaigns refused (~14 s). Built always; its tests skip, saying why, without NAVMC_MPI or mpirun.
add_navmc_test(NAME montecarlo_mpi_cli_test SOURCES mpi_cli_test.cpp LIBS navmc_montecarlo LABELS cli mpi TIMEOUT 120)
if(NAVMC_MPI AND MPIEXEC_EXECUTABLE)
  set(_navmc_mpiexec "${MPIEXEC_EXECUTABLE}")
else()
  set(_navmc_mpiexec "")
endif()
target_compile_definitions(montecarlo_mpi_cli_test PRIVATE NAVMC_EXE="$<TARGET_FILE:navmc>"
  NAVMC_MPIEXEC="${_navmc_mpiexec}" NAVMC_MPI_BUILT=$<BOOL:${NAVMC_MPI}>)
add_dependencies(montecarlo_mpi_cli_test navmc)
# Its refusal cases as a second ctest entry, so each entry stays under ~10 s and both can run at once.
set_tests_properties(montecarlo_mpi_cli_test PROPERTIES
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR};GTEST_FILTER=-*Refused")
add_test(NAME montecarlo_mpi_refusal_test COMMAND montecarlo_mpi_cli_test --gtest_filter=*Refused)
set_tests_properties(montecarlo_mpi_refusal_test PROPERTIES LABELS "cli;mpi" TIMEOUT 60
  ENVIRONMENT "NAVMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# Issue 16: recorded states follow the cell's layout (23 with scale factors): vocabulary, NEES
# over the joint P, resume, message codec, analysis dof (~3 s).
add_navmc_test(NAME montecarlo_recorded_layout_test SOURCES recorded_layout_test.cpp LIBS navmc_montecarlo navmc_analysis TIMEOUT 120)
