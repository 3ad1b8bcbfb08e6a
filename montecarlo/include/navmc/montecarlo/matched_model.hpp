#pragma once
/// @file
/// Whether a cell's truth and filter share every stochastic model, so that the chi-square
/// consistency bounds apply (written by the driver as the cell attributes `matched_model` and
/// `matched_model_reason`, montecarlo/SCHEMA.md).

#include "navmc/run/scenario.hpp"

#include <string>

namespace navmc::mc {

struct MatchedModel {
  bool matched = false;
  std::string reason;  ///< the rule that held, or "not matched: " + every violated condition
};

/// The rule, evaluated on the cell's effective scenario (all factors applied):
///  - filter variance scales (pseudorange, pseudorange rate, process noise) all 1;
///  - filter IMU grade = truth IMU grade, and the filter's IMU noise PSDs, bias processes, bias P0
///    and clock PSDs equal those derive_filter_config() derives from the truth (no `[filter]`
///    override of a stochastic model);
///  - the truth IMU has no term the filter does not model (fixed bias, scale factor,
///    misalignment, g-sensitivity, quantization);
///  - no correlated GPS errors (iono, tropo, satellite clock, multipath all off): the filter
///    treats every pseudorange error as white;
///  - initial errors drawn from P0 (filter.init = "truth");
///  - no jamming (its C/N0-dependent noise is not the filter's R).
MatchedModel matched_model(const Scenario& s);

}  // namespace navmc::mc
