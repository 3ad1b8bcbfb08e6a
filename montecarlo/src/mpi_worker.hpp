#pragma once
// A rank other than 0 of an MPI campaign: asks rank 0 for blocks while it has idle threads,
// computes them on its TicketPool and sends every finished run back, until rank 0 has no more
// blocks or says stop.
#include "navmc/montecarlo/mpi_campaign.hpp"

namespace navmc::mc::mpi_detail {

/// Returns after rank 0's kBye. `threads`: this rank's compute threads.
void run_worker(const Campaign& campaign, const RunOptions& options, const MpiCampaignOptions& mpi, int threads);

/// Wait for rank 0's kBye, dropping anything else (a worker that could not start).
void wait_for_bye();

}  // namespace navmc::mc::mpi_detail
