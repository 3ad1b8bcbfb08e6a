// Results writer: chunks that depend on the runs before (the innovations table, [N] rows
// appended run after run, and each run's innovation offsets into it) cannot be built beside the
// run like the other histories. The serial stage only places the rows (copying them into the
// table's open chunk); every full chunk of the table, and each run's offsets, is queued, deflated
// by whichever parallel stage calls encode_run next (ResultsWriter::encode_run), and stored in
// queue order at the next commit point, together with the table's partial last chunk, so that a
// commit point leaves every row of its runs in the file. The chunks are those HDF5's own pipeline
// (fill, shuffle, deflate) makes.
#include "results_writer_impl.hpp"

#include <algorithm>
#include <cstring>

namespace navmc::mc {

namespace ds = schema::ds;

namespace {

// Never throws: a job that failed must still end (the serial stage waits for it).
void deflate_job(ResultsWriter::Impl::ChunkJob& job) noexcept {
  try {
    job.chunks = encode_rows(*job.plan, job.rows.data(), job.n_rows);
  } catch (...) {
    job.error = std::current_exception();
  }
}

}  // namespace

void ResultsWriter::Impl::queue_chunks(std::shared_ptr<ChunkJob> job) {
  jobs.push_back(job);
  const std::lock_guard lock(jobs_mutex);
  jobs_queued.push_back(std::move(job));
}

void ResultsWriter::Impl::append_innovation_rows(const schema::InnovationRecord* rows, std::size_t m) {
  const ChunkPlan& plan = *plans[static_cast<std::size_t>(cell)].innovations;
  const hsize_t per = plan.epochs_per_chunk;
  if (!innovation_tail_loaded) {
    // The last chunk as the file holds it (a resumed file, or a cell left and reopened).
    innovation_tail_first = static_cast<hsize_t>(innovation_end) / per * per;
    innovation_tail.resize(static_cast<std::size_t>(static_cast<hsize_t>(innovation_end) - innovation_tail_first));
    if (!innovation_tail.empty()) {
      const h5::Id mem = schema::innovation_type(/*stored_form=*/true);
      h5::read(d(ds::kInnovations), mem, {innovation_tail_first}, {innovation_tail.size()}, innovation_tail.data());
    }
    innovation_tail_loaded = true;
  }
  std::size_t i = 0;
  while (i < m) {
    const std::size_t take = std::min<std::size_t>(m - i, static_cast<std::size_t>(per) - innovation_tail.size());
    innovation_tail.insert(innovation_tail.end(), rows + i, rows + i + take);
    i += take;
    innovation_tail_stored = false;
    if (innovation_tail.size() < per) break;
    auto job = std::make_shared<ChunkJob>();
    job->plan = &plan;
    job->dataset = ds::kInnovations;
    job->offset = {innovation_tail_first};
    job->axis = 0;
    job->rows.resize(innovation_tail.size() * sizeof(schema::InnovationRecord));
    std::memcpy(job->rows.data(), innovation_tail.data(), job->rows.size());
    job->n_rows = per;
    queue_chunks(std::move(job));
    innovation_tail.clear();
    innovation_tail_first += per;
    innovation_tail_stored = true;  // nothing left to store
  }
}

void ResultsWriter::Impl::deflate_queued_chunks() const {
  for (;;) {
    std::shared_ptr<ChunkJob> job;
    {
      const std::lock_guard lock(jobs_mutex);
      if (jobs_queued.empty()) return;
      job = std::move(jobs_queued.front());
      jobs_queued.pop_front();
      job->state = ChunkJob::State::kTaken;
    }
    deflate_job(*job);
    {
      const std::lock_guard lock(jobs_mutex);
      job->state = ChunkJob::State::kDone;
    }
    jobs_done.notify_all();
  }
}

void ResultsWriter::Impl::store_queued_chunks() {
  if (!jobs.empty()) {
    // What no parallel stage took yet is deflated here; what one is deflating is waited for.
    std::vector<std::shared_ptr<ChunkJob>> mine;
    {
      const std::lock_guard lock(jobs_mutex);
      for (const auto& j : jobs)
        if (j->state == ChunkJob::State::kQueued) {
          j->state = ChunkJob::State::kTaken;
          mine.push_back(j);
        }
      jobs_queued.clear();  // every queued job is one of `jobs`
    }
    for (const auto& j : mine) {
      deflate_job(*j);
      const std::lock_guard lock(jobs_mutex);
      j->state = ChunkJob::State::kDone;
    }
    std::unique_lock lock(jobs_mutex);
    jobs_done.wait(lock, [&] {
      return std::all_of(jobs.begin(), jobs.end(), [](const auto& j) { return j->state == ChunkJob::State::kDone; });
    });
    lock.unlock();
    for (const auto& j : jobs) {
      if (j->error) std::rethrow_exception(j->error);
      std::vector<hsize_t> at = j->offset;
      for (const EncodedChunk& c : j->chunks) {
        at[j->axis] = j->offset[j->axis] + c.epoch;
        h5::write_chunk(d(j->dataset), at, c.filter_mask, c.bytes.data(), c.bytes.size());
      }
    }
    jobs.clear();
  }
  if (!innovation_tail_stored) {
    const ChunkPlan& plan = *plans[static_cast<std::size_t>(cell)].innovations;
    const std::vector<EncodedChunk> c = encode_rows(plan, innovation_tail.data(), innovation_tail.size());
    h5::write_chunk(d(ds::kInnovations), {innovation_tail_first}, c.at(0).filter_mask, c.at(0).bytes.data(),
                    c.at(0).bytes.size());
    innovation_tail_stored = true;
  }
}

}  // namespace navmc::mc
