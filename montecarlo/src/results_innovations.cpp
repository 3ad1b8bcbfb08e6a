// Results writer: the innovations table ([N] rows appended run after run) stored as chunks the
// writer builds itself. A run's rows land wherever the runs before it ended, so unlike the
// per-run histories its chunks cannot be built beside the run: the serial stage only copies the
// rows into the open chunk; each chunk that fills up is queued, deflated by whichever parallel
// stage calls encode_run next (ResultsWriter::encode_run), and stored in row order at the next
// commit point, together with the partial last chunk, so that a commit point leaves every row of
// its runs in the file. The chunks are those HDF5's own pipeline (fill, shuffle, deflate) makes.
#include "results_writer_impl.hpp"

#include <algorithm>

namespace navmc::mc {

namespace ds = schema::ds;

namespace {

EncodedChunk encode_chunk(const ChunkPlan& plan, const std::vector<schema::InnovationRecord>& rows) {
  std::vector<EncodedChunk> c = encode_rows(plan, rows.data(), rows.size());
  return std::move(c.at(0));
}

}  // namespace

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
  if (m == 0) return;
  innovation_tail_stored = false;
  std::size_t i = 0;
  while (i < m) {
    const std::size_t take = std::min<std::size_t>(m - i, static_cast<std::size_t>(per) - innovation_tail.size());
    innovation_tail.insert(innovation_tail.end(), rows + i, rows + i + take);
    i += take;
    if (innovation_tail.size() < per) break;
    auto job = std::make_shared<InnovationJob>();
    job->plan = &plan;
    job->first = innovation_tail_first;
    job->rows.swap(innovation_tail);
    innovation_tail.reserve(static_cast<std::size_t>(per));
    innovation_tail_first += per;
    jobs.push_back(job);
    const std::lock_guard lock(jobs_mutex);
    jobs_queued.push_back(std::move(job));
  }
  innovation_tail_stored = innovation_tail.empty();
}

void ResultsWriter::Impl::deflate_queued_chunks() const {
  for (;;) {
    std::shared_ptr<InnovationJob> job;
    {
      const std::lock_guard lock(jobs_mutex);
      if (jobs_queued.empty()) return;
      job = std::move(jobs_queued.front());
      jobs_queued.pop_front();
      job->state = InnovationJob::State::kTaken;
    }
    EncodedChunk c = encode_chunk(*job->plan, job->rows);
    {
      const std::lock_guard lock(jobs_mutex);
      job->chunk = std::move(c);
      job->state = InnovationJob::State::kDone;
    }
    jobs_done.notify_all();
  }
}

void ResultsWriter::Impl::store_innovation_chunks() {
  if (!jobs.empty()) {
    // What no parallel stage took yet is deflated here; what one is deflating is waited for.
    std::vector<std::shared_ptr<InnovationJob>> mine;
    {
      const std::lock_guard lock(jobs_mutex);
      for (const auto& j : jobs)
        if (j->state == InnovationJob::State::kQueued) {
          j->state = InnovationJob::State::kTaken;
          mine.push_back(j);
        }
      jobs_queued.clear();  // they are all jobs of this cell, in `jobs`
    }
    for (const auto& j : mine) {
      EncodedChunk c = encode_chunk(*j->plan, j->rows);
      const std::lock_guard lock(jobs_mutex);
      j->chunk = std::move(c);
      j->state = InnovationJob::State::kDone;
    }
    std::unique_lock lock(jobs_mutex);
    jobs_done.wait(lock, [&] {
      return std::all_of(jobs.begin(), jobs.end(),
                         [](const auto& j) { return j->state == InnovationJob::State::kDone; });
    });
    lock.unlock();
    for (const auto& j : jobs)
      h5::write_chunk(d(ds::kInnovations), {j->first}, j->chunk.filter_mask, j->chunk.bytes.data(),
                      j->chunk.bytes.size());
    jobs.clear();
  }
  if (!innovation_tail_stored) {
    const ChunkPlan& plan = *plans[static_cast<std::size_t>(cell)].innovations;
    const EncodedChunk c = encode_chunk(plan, innovation_tail);
    h5::write_chunk(d(ds::kInnovations), {innovation_tail_first}, c.filter_mask, c.bytes.data(), c.bytes.size());
    innovation_tail_stored = true;
  }
}

}  // namespace navmc::mc
