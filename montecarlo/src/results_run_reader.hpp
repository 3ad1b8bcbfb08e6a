#pragma once
// Reads completed runs of a results file back into RunResult, exactly as the writer stored them
// (every value the writer writes and the statistics accumulator reads round-trips bit for bit):
// `navmc merge` re-commits the runs of its shards through the writer, in run order, so that the
// merged file is the file a single process would have written. Private to the montecarlo library.

#include "navmc/montecarlo/h5.hpp"
#include "navmc/run/run_record.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace navmc::mc {

class RunReader {
 public:
  /// Open `path` read-only. @throws std::runtime_error
  explicit RunReader(const std::string& path);
  const std::string& path() const { return path_; }
  const h5::Id& file() const { return file_; }
  /// Open cell `index` (reads its record times and run_done flags).
  void open_cell(int index, std::uint32_t runs);
  bool done(std::uint32_t run) const { return done_[run] != 0; }
  /// The open cell's group (merge copies stored chunks from it).
  const h5::Id& cell_group() const { return group_; }
  /// Run `run` of the open cell (must be done). @throws std::runtime_error
  RunResult read(std::uint32_t run, std::uint64_t seed) const;

 private:
  bool has(const char* name) const { return ds_.count(name) != 0; }
  const h5::Id& d(const char* name) const;
  void read_records(std::uint32_t r, RunResult& run) const;
  void read_innovations(std::uint32_t r, RunResult& run) const;

  std::string path_;
  h5::Id file_;
  int cell_ = -1;
  h5::Id group_;
  std::map<std::string, h5::Id, std::less<>> ds_;
  std::vector<double> times_;
  std::vector<std::uint8_t> done_;
  hsize_t showcase_runs_ = 0;
};

}  // namespace navmc::mc
