#pragma once
/// @file
/// Outputs of `navmc characterize`: the grade file text, the Markdown report and the data files
/// that analysis/plots/characterize_plots.py turns into figures.
///
/// Data files written to the report directory:
///   allan.csv    channel,tau_s,adev,adev_low,adev_high,clusters,fit,fit_quantization,fit_white,
///                fit_rrw,fit_gm     (SI rate units: rad/s, m/s^2; low/high = 1-sigma interval
///                1/sqrt(2(K-1)); fit* = the term fit used for the grade and its components)
///   acf.csv      channel,lag_s,acf,model       (U^2; model = fitted exponential, 0 if none)
///   summary.json per-channel estimates (SI) and the run facts, for the script's annotations.

#include "navmc/imu/characterize.hpp"

#include <string>

namespace navmc {

/// Grade-file TOML of `c.model` via format_imu_grade(); provenance names the record.
std::string characterization_grade_text(const Characterization& c, const std::string& name,
                                        const std::string& source_description);

/// Write allan.csv, acf.csv and summary.json into `dir` (created if missing).
/// @throws std::runtime_error if a file cannot be written.
void write_characterization_data(const Characterization& c, const std::string& dir);

/// Markdown report. `log` may be null (data not from a file); `grade_file` is the path written;
/// `plots_note` is empty if the figures were made, else why not (shown in the report).
std::string format_characterization_report(const Characterization& c, const StaticLogStats* log,
                                           const std::string& source, const std::string& grade_file,
                                           const std::string& plots_note);

}  // namespace navmc
