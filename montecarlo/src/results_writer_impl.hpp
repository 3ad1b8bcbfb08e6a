#pragma once
// State of a ResultsWriter shared by the files that implement it (results_file.hpp lists them).
// Private to the montecarlo library.

#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/input_files.hpp"
#include "navmc/montecarlo/results_file.hpp"
#include "navmc/montecarlo/results_schema.hpp"

#include <chrono>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace navmc::mc {

struct ResultsWriter::Impl {
  std::string path;
  const Campaign* campaign = nullptr;
  int deflate = 4;
  h5::Id file;
  // Open datasets of the current cell.
  int cell = -1;
  h5::Id group;
  std::map<std::string, h5::Id, std::less<>> ds;
  std::vector<double> times;  // record times of the current cell
  hsize_t epochs = 0;         // epoch extent of the current cell
  std::int64_t innovation_end = 0;
  bool closed = false;

  // ---- layout (results_layout.cpp) ----
  /// K = min([output] trajectory_runs, R).
  hsize_t showcase_runs() const;
  /// Whether dataset `d` exists in cell `c` of this campaign (store mode, options).
  bool stored_in(const schema::DatasetDef& d, const Cell& c) const;
  void create_layout(const SessionInfo& session);

  // ---- the open cell (results_file.cpp) ----
  void open_cell(int index);
  void close_cell();
  const h5::Id& d(const char* name) const {
    const auto it = ds.find(name);
    if (it == ds.end()) throw std::logic_error(std::string("results writer: dataset ") + name + " not open");
    return it->second;
  }
  bool has(const char* name) const { return ds.count(name) != 0; }
  /// Grow every epoch-axis dataset of the open cell to `n` epochs.
  void grow_epochs(hsize_t n);
  template <typename T>
  void put_run(const char* name, std::uint32_t run, T value) {
    h5::write(d(name), {run}, {1}, &value);
  }

  // ---- one run and the statistics (results_run.cpp) ----
  void write_run(int cell_index, const RunResult& run, const EnsembleAccumulator& acc);
  void write_stats(const EnsembleAccumulator& acc);

 private:
  void extend_epoch_axis(int cell_index, const RunResult& run, const EnsembleAccumulator& acc);
  void write_run_scalars(std::uint32_t r, const RunResult& run);
  void write_histories(std::uint32_t r, const RunResult& run);
  void write_covariance(std::uint32_t r, const RunResult& run);
  void write_innovations(std::uint32_t r, const RunResult& run);
  void write_whiteness(std::uint32_t r, const RunResult& run);
  void write_showcase(std::uint32_t r, const RunResult& run);
  void commit(std::uint32_t r, const RunResult& run, const EnsembleAccumulator& acc);
};

/// Session attributes (start time, host, threads; end time "" and state "running").
void write_session_attrs(const h5::Id& file, const SessionInfo& session);

/// Root `input_files` / `input_digests` (results_inputs.cpp).
void write_input_attrs(const h5::Id& file, const std::vector<InputFile>& inputs);
/// @throws ConfigError naming the first input file whose digest differs from the one `path`
/// stores (or the lists when files were added or removed); reads only
void check_inputs_unchanged(const schema::AttrReader& root, const std::string& path,
                            const std::vector<InputFile>& inputs);

/// Open `path` for writing (not SWMR), retrying while another process holds HDF5's file lock
/// (a reader in the middle of opening the file), for up to `wait`. @throws h5::FileLockedError
h5::Id open_for_writing(const std::string& path, bool clear_status_flags, std::chrono::milliseconds wait);

}  // namespace navmc::mc
