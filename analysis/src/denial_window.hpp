#pragma once
// The GPS-denial window of a cell, as CampaignFile reports it (CellInfo::denial_*): from the
// completed runs' own windows (format 1.2) or, for older files or cells without a completed run,
// from the cell's outage and jamming schedule. Internal to the analysis library.

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/results_schema.hpp"

#include <string>

namespace navmc::analysis::detail {

/// The hull of the cell's scheduled outages and of its jammer's J/S > 0 dB interval.
void window_from_schedule(CellInfo& c);

/// The hull of the completed runs' windows, read in blocks of runs (memory independent of R);
/// false when no run is complete (c unchanged).
bool window_from_runs(const mc::h5::Id& g, const mc::schema::CellExtent& e, const std::string& where, CellInfo& c);

}  // namespace navmc::analysis::detail
