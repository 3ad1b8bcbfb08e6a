#pragma once
/// @file
/// `navmc analyze` and `navmc check` as library calls: analyse every (or the chosen) cell, write
/// DIR/report.md, DIR/summary.json (every number of the report) and DIR/figures/*.png (via the
/// Python script analysis/plots/navmc_plots.py, when python3 with matplotlib, h5py and numpy is
/// available), and evaluate the consistency verdicts of matched-model cells.

#include "navmc/analysis/cell_analysis.hpp"

#include <string>
#include <vector>

namespace navmc::analysis {

/// Analyse the cells named in `cells` (all when empty). @throws AnalysisInputError
std::vector<CellAnalysis> analyze_campaign(const CampaignFile& file, const AnalysisOptions& options,
                                           const std::vector<std::string>& cells = {});

/// Drift of the horizontal / vertical error at the end of the outage versus outage length for
/// cells that differ only in `outage_s` (one series per IMU grade and coupling, and any other
/// factor).
struct DriftPoint {
  double outage_length = 0.0;  ///< (s)
  std::string cell;
  DistributionSummary horizontal, vertical;  ///< (m)
  double cep = 0.0;
  double reconvergence_time = 0.0;  ///< (s)
};
struct DriftSeries {
  std::string label;       ///< e.g. "imu_grade=tactical, coupling=tight"
  std::string imu_grade, coupling;
  std::vector<DriftPoint> points;  ///< by increasing outage length
};
std::vector<DriftSeries> drift_series(const std::vector<CellAnalysis>& cells);

struct ReportOptions {
  std::string out_dir = "analysis";
  std::string plot_cell;   ///< cell whose run is plotted ("" = first matched cell, else first cell)
  int plot_run = 0;        ///< run index plotted (the paper's figures 8-1 .. 8-15)
  bool plots = true;
  std::string python;      ///< interpreter ("" = NAVMC_PYTHON, /usr/bin/python3, python3)
  std::string plots_script;  ///< "" = NAVMC_PLOTS env or the source tree's script
};

struct ReportResult {
  std::string report_path, json_path;
  bool figures = false;
  std::string figure_message;  ///< why figures are missing, or what was made
  std::vector<std::string> figure_files;  ///< relative to out_dir
};

/// Write report.md, summary.json and the figures. @throws std::runtime_error on I/O failure
ReportResult write_report(const CampaignFile& file, const std::vector<CellAnalysis>& cells,
                          const AnalysisOptions& options, const ReportOptions& report);

/// Plain-text verdict of `check`: one line per cell and, for failed matched-model cells, one line
/// per failed test with its size. Returns the failures of matched cells.
std::vector<Failure> check_campaign(const std::vector<CellAnalysis>& cells, std::string& text);

}  // namespace navmc::analysis
