// Results writer: the commit point. Runs are written as they come (their histories as stored
// chunks, their per-run rows staged in memory); every kCommitRuns runs, kCommitInterval, at the
// end of a cell and before statistics are written, the pending runs are committed: staged rows,
// accumulator slot, flush, run_done flags, flush (protocol in results_file.hpp and SCHEMA.md).
#include "results_writer_impl.hpp"

#include <fmt/format.h>

namespace navmc::mc {

namespace ds = schema::ds;

void ResultsWriter::Impl::stage(const char* name, h5::Type type, bool reason, std::uint32_t run, const void* row,
                                std::size_t bytes) {
  auto it = staged.find(name);
  if (it == staged.end()) it = staged.emplace(name, Staged{type, reason, bytes, {}, {}}).first;
  Staged& s = it->second;
  if (s.row_bytes != bytes || s.type != type || s.reason != reason)
    throw std::logic_error(std::string("results writer: rows of ") + name + " staged with different types");
  if (!s.runs.empty() && run <= s.runs.back())
    throw std::logic_error(fmt::format("results writer: {}: run {} staged after run {}", name, run, s.runs.back()));
  s.runs.push_back(run);
  const auto* p = static_cast<const unsigned char*>(row);
  s.bytes.insert(s.bytes.end(), p, p + bytes);
}

void ResultsWriter::Impl::write_staged() {
  const h5::Id reason_type = h5::fixed_string_type(schema::kReasonBytes);
  for (auto& [name, s] : staged) {
    if (s.runs.empty()) continue;
    const h5::Id& set = d(name.c_str());
    const std::vector<hsize_t> dims = h5::dims(set);
    // One hyperslab per run of consecutive run indices (all of them for a file owning every run).
    for (std::size_t i = 0, j = 0; i < s.runs.size(); i = j) {
      for (j = i + 1; j < s.runs.size() && s.runs[j] == s.runs[j - 1] + 1;) ++j;
      std::vector<hsize_t> start(dims.size(), 0), count = dims;
      start[0] = s.runs[i];
      count[0] = j - i;
      const void* rows = s.bytes.data() + i * s.row_bytes;
      if (s.reason) h5::write(set, reason_type, start, count, rows);
      else h5::write(set, s.type, start, count, rows);
    }
    s.runs.clear();
    s.bytes.clear();
  }
}

void ResultsWriter::Impl::write_slot(std::uint64_t ordinal, std::uint32_t run, const EnsembleAccumulator& acc) {
  const hsize_t slot = ordinal % 2;
  const hsize_t rows = static_cast<hsize_t>(acc.epochs());
  h5::write(d(ds::kAccumulator), {slot, 0, 0}, {1, rows, static_cast<hsize_t>(acc.width())}, acc.raw().data());
  const auto last = static_cast<std::int64_t>(run);
  h5::write(d(ds::kAccumulatorLastRun), {slot}, {1}, &last);
}

void ResultsWriter::Impl::write_flags(std::size_t count) {
  const std::vector<std::uint8_t> ones(count, 1);
  for (std::size_t i = 0, j = 0; i < count; i = j) {
    for (j = i + 1; j < count && pending[j] == pending[j - 1] + 1;) ++j;
    h5::write(d(ds::kRunDone), {pending[i]}, {j - i}, ones.data());
  }
  pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(count));
  pending_ordinal.erase(pending_ordinal.begin(), pending_ordinal.begin() + static_cast<std::ptrdiff_t>(count));
}

// The state after the cell's i-th owned run always goes to accumulator slot i % 2 (what resume
// reads), and a slot is written only while the other one holds the state after the last run
// whose flag is set. Both the last two states are written, so the slots end the cell as a
// run-by-run commit leaves them, whatever the commit points were (files identical across thread
// counts and resumes).
void ResultsWriter::Impl::commit_pending(const EnsembleAccumulator& acc) {
  if (pending.empty()) return;
  store_queued_chunks();
  write_staged();
  const std::size_t n = pending.size();
  const std::uint64_t b = pending_ordinal.back(), first = pending_ordinal.front();
  const std::uint32_t run_before_last = n >= 2 ? pending[n - 2] : 0;
  const bool last_slot_committed = first > 0 && b % 2 == (first - 1) % 2;
  if (last_slot_committed) {
    // Slot b % 2 holds the committed state: commit the runs before the last through the other.
    write_slot(b - 1, run_before_last, before_last);
    h5::flush(file);
    write_flags(n - 1);
    h5::flush(file);
    write_slot(b, pending.back(), acc);
    h5::flush(file);
    write_flags(1);
    h5::flush(file);
    return;
  }
  write_slot(b, pending.back(), acc);
  h5::flush(file);
  write_flags(n);
  h5::flush(file);
  // Slot (b - 1) % 2 is free now; it reaches the disk with the next flush.
  if (n >= 2) write_slot(b - 1, run_before_last, before_last);
}

}  // namespace navmc::mc
