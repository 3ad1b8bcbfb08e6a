# montecarlo layer (campaign driver) — see issue 5 and montecarlo/SCHEMA.md.
add_library(navmc_montecarlo STATIC
  src/campaign.cpp
  src/factors.cpp
  src/input_files.cpp
  src/sha256.cpp
  src/accumulator.cpp
  src/file_extent.cpp
  src/h5.cpp
  src/h5_attributes.cpp
  src/h5_datasets.cpp
  src/h5_chunks.cpp
  src/results_schema.cpp
  src/results_layout.cpp
  src/results_run.cpp
  src/results_stats.cpp
  src/results_chunks.cpp
  src/results_commit.cpp
  src/results_resume.cpp
  src/results_inputs.cpp
  src/results_file.cpp
  src/results_digest.cpp
  src/results_identity.cpp
  src/build_identity.cpp
  src/run_selection.cpp
  src/results_run_reader.cpp
  src/results_merge.cpp
  src/results_space.cpp
  src/results_innovations.cpp
  src/session_lock.cpp
  src/size_estimate.cpp
  src/campaign_runner.cpp
  src/matched_model.cpp
  src/lincov_output.cpp
  src/run_result_codec.cpp)
target_include_directories(navmc_montecarlo PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>")
find_package(ZLIB REQUIRED)  # chunks deflated off the writer stage, as HDF5's deflate filter does
target_link_libraries(navmc_montecarlo PUBLIC navmc::core TBB::tbb PRIVATE ZLIB::ZLIB $<BUILD_INTERFACE:navmc_options>)
if(TARGET HDF5::HDF5)
  target_link_libraries(navmc_montecarlo PUBLIC HDF5::HDF5)
else()
  target_include_directories(navmc_montecarlo SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(navmc_montecarlo PUBLIC ${HDF5_C_LIBRARIES})
  target_compile_definitions(navmc_montecarlo PUBLIC ${HDF5_C_DEFINITIONS} ${HDF5_DEFINITIONS})
endif()

# MPI campaigns (NAVMC_MPI): a separate library, so that navmc_montecarlo and the installed
# package never depend on MPI; only the navmc program links it.
if(NAVMC_MPI)
  add_library(navmc_montecarlo_mpi STATIC
    src/mpi_campaign.cpp
    src/mpi_coordinator.cpp
    src/mpi_worker.cpp
    src/mpi_ticket_pool.cpp)
  target_link_libraries(navmc_montecarlo_mpi PUBLIC navmc_montecarlo MPI::MPI_CXX PRIVATE navmc_options)
  target_compile_definitions(navmc_montecarlo_mpi PUBLIC NAVMC_HAVE_MPI=1)
endif()
