#pragma once
/// @file
/// HDF5 form of a LinCov result (lincov/lincov.hpp): one group, the same in a `navmc lincov`
/// file (group `/lincov`) and in a campaign cell (`cells/cell_NNNN/lincov`, `[output] lincov`).
/// Layout and units: montecarlo/SCHEMA.md, "LinCov group".

#include "navmc/lincov/lincov.hpp"
#include "navmc/montecarlo/h5.hpp"

#include <string>

namespace navmc::mc {

struct LinCovOutputOptions {
  /// N > 0: also store the two-sided (1 - band_alpha) band an N-run ensemble RMS would have
  /// around each predicted NED RMS (`ned_rms_band_lo/hi`); 0: no band.
  long long runs_equivalent = 0;
  double band_alpha = 0.05;  ///< per-value two-sided level of that band (-), in (0, 1)
};

/// Write the LinCov group `name` under `parent`.
void write_lincov_group(const h5::Id& parent, const std::string& name, const Scenario& scenario,
                        const lincov::NominalPass& nominal, const lincov::LinCovResult& result,
                        const LinCovOutputOptions& options);

/// Per record epoch the predicted NED RMS (pos m, vel m/s, rpy deg) of the true error and the
/// filter's own sigma, as stored in the group; for the analysis overlay and tests.
struct LinCovNed {
  std::vector<double> t;                                    ///< (s)
  std::vector<std::array<double, 9>> rms, sigma;            ///< true-error RMS, filter sigma
  std::vector<std::array<double, 9>> mean;                  ///< true-error mean (deterministic part)
};
LinCovNed lincov_ned(const lincov::NominalPass& nominal, const lincov::LinCovResult& result);

/// `[output] lincov`: compute the LinCov prediction of `cell_scenario` and write it as group
/// `lincov` of the cell group; a scenario LinCov does not support gets the group with only its
/// `unsupported` attribute (the reason).
void write_cell_lincov(const h5::Id& cell_group, const Scenario& cell_scenario);

/// Root format of a `navmc lincov` file.
inline constexpr const char* kLinCovFormatName = "navmc-lincov";

/// Create `path` (truncating it) with root attributes `format` = "navmc-lincov",
/// `format_version` = [1, 3] and the scenario's name, and the group `/lincov`.
void write_lincov_file(const std::string& path, const Scenario& scenario, const lincov::NominalPass& nominal,
                       const lincov::LinCovResult& result, const LinCovOutputOptions& options);

}  // namespace navmc::mc
