#include "navmc/montecarlo/run_result_codec.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace navmc::mc {
namespace {

// A field added to RunResult or EpochRecord must be added here too, or it would silently not
// cross ranks: the sizes pin the layouts this codec was written for (x86-64 / LP64).
static_assert(sizeof(SatelliteInnovation) == 16, "SatelliteInnovation changed: update run_result_codec.cpp");
static_assert(sizeof(EpochRecord) == 1120, "EpochRecord changed: update run_result_codec.cpp and its round-trip test");
static_assert(sizeof(RunResult) == 720, "RunResult changed: update run_result_codec.cpp and its round-trip test");

// "NVRR" + layout version 2 (2: state vectors, block NEES and covariances sized by the run's
// recorded layout).
constexpr std::uint32_t kTag = 0x5252564eu + 2u;

class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    put_bytes(s.data(), s.size());
  }
  template <class M>
  void put_matrix(const M& m) {
    put(static_cast<std::int64_t>(m.rows()));
    put(static_cast<std::int64_t>(m.cols()));
    put_bytes(m.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
  }

 private:
  std::string& out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    std::memcpy(&v, take(sizeof(T)), sizeof(T));
    return v;
  }
  template <class T>
  void get(T& v) { v = get<T>(); }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    const char* p = take(n);
    return std::string(p, n);
  }
  template <class M>
  void get_matrix(M& m) {
    const auto rows = get<std::int64_t>(), cols = get<std::int64_t>();
    if (rows != m.rows() || cols != m.cols())
      throw std::runtime_error(fmt::format("RunResult message: a {}x{} matrix where {}x{} was expected", rows,
                                           cols, m.rows(), m.cols()));
    std::memcpy(m.data(), take(sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size())),
                sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
  }
  /// A dynamic-size vector or matrix (RecordVec, BlockNeesVec, RecordCov): resized to the stored
  /// rows x cols, which must fit its compile-time bound and the message.
  template <class M>
  void get_sized(M& m) {
    const auto rows = get<std::int64_t>(), cols = get<std::int64_t>();
    const bool fits = rows >= 0 && cols >= 0 && (M::MaxRowsAtCompileTime < 0 || rows <= M::MaxRowsAtCompileTime) &&
                      (M::MaxColsAtCompileTime < 0 || cols <= M::MaxColsAtCompileTime) &&
                      (M::ColsAtCompileTime < 0 || cols == M::ColsAtCompileTime);
    if (!fits || static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) >
                     (in_.size() - pos_) / sizeof(typename M::Scalar))
      throw std::runtime_error(fmt::format("RunResult message: a {}x{} matrix that does not fit", rows, cols));
    m.resize(rows, cols);
    std::memcpy(m.data(), take(sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size())),
                sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
  }
  /// A count of elements each at least `min_bytes` long (refuses counts the message cannot hold).
  std::size_t get_count(std::size_t min_bytes) {
    const auto n = get<std::uint64_t>();
    if (min_bytes > 0 && n > (in_.size() - pos_) / min_bytes)
      throw std::runtime_error("RunResult message: truncated (a count exceeds the message)");
    return static_cast<std::size_t>(n);
  }
  bool at_end() const { return pos_ == in_.size(); }

 private:
  const char* take(std::size_t n) {
    if (n > in_.size() - pos_) throw std::runtime_error("RunResult message: truncated");
    const char* p = in_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

void put_record(Writer& w, const EpochRecord& r) {
  w.put(r.t);
  w.put_matrix(r.error);
  w.put_matrix(r.sigma);
  w.put(r.nees);
  w.put(r.nees_dof);
  w.put_matrix(r.block_nees);
  w.put(r.nis);
  w.put(r.nis_dof);
  w.put(r.n_satellites);
  w.put(r.n_rejected);
  w.put(r.events);
  w.put_matrix(r.pos_error_ned);
  w.put_matrix(r.vel_error_ned);
  w.put_matrix(r.att_error_rpy_deg);
  w.put_matrix(r.att_error_ned_deg);
  w.put(static_cast<std::uint64_t>(r.innovations.size()));
  for (const SatelliteInnovation& s : r.innovations) {
    w.put(static_cast<std::int32_t>(s.prn));
    w.put(static_cast<std::int32_t>(s.kind));
    w.put(s.normalized);
    w.put(static_cast<std::uint8_t>(s.accepted));
  }
  w.put(r.truth_states);
  w.put(r.estimate_states);
}

void get_record(Reader& in, EpochRecord& r) {
  in.get(r.t);
  in.get_sized(r.error);
  in.get_sized(r.sigma);
  in.get(r.nees);
  in.get(r.nees_dof);
  in.get_sized(r.block_nees);
  in.get(r.nis);
  in.get(r.nis_dof);
  in.get(r.n_satellites);
  in.get(r.n_rejected);
  in.get(r.events);
  in.get_matrix(r.pos_error_ned);
  in.get_matrix(r.vel_error_ned);
  in.get_matrix(r.att_error_rpy_deg);
  in.get_matrix(r.att_error_ned_deg);
  r.innovations.resize(in.get_count(13));
  for (SatelliteInnovation& s : r.innovations) {
    s.prn = in.get<std::int32_t>();
    s.kind = static_cast<filter::MeasurementKind>(in.get<std::int32_t>());
    s.normalized = in.get<float>();
    s.accepted = in.get<std::uint8_t>() != 0;
  }
  in.get(r.truth_states);
  in.get(r.estimate_states);
}

}  // namespace

void encode_run_result(const RunResult& run, std::string& out) {
  Writer w(out);
  w.put(kTag);
  w.put(run.seed);
  w.put(run.run_index);
  w.put(static_cast<std::int32_t>(run.status));
  w.put_string(run.reason);
  w.put(static_cast<std::uint8_t>(run.large_error));
  w.put(run.large_error_time);
  w.put(static_cast<std::int32_t>(run.n_states));
  w.put(static_cast<std::uint64_t>(run.records.size()));
  for (const EpochRecord& r : run.records) put_record(w, r);
  w.put(static_cast<std::uint64_t>(run.covariances.size()));
  for (const RecordCov& p : run.covariances) w.put_matrix(p);
  w.put(run.gps_epochs);
  w.put(run.updates);
  w.put(run.measurements);
  w.put(run.rejected);
  w.put(static_cast<std::int32_t>(run.min_satellites));
  w.put(static_cast<std::int32_t>(run.max_satellites));
  w.put(run.mean_satellites);
  w.put(run.wall_time_s);
  for (const WhitenessSums& s : run.whiteness) {
    w.put(s.lag_sum);
    w.put(s.lag_count);
    w.put(s.sq_sum);
    w.put(s.sq_count);
  }
  w.put(run.denial_start);
  w.put(run.denial_end);
}

std::string encode_run_result(const RunResult& run) {
  std::string out;
  encode_run_result(run, out);
  return out;
}

RunResult decode_run_result(std::string_view bytes) {
  Reader in(bytes);
  if (in.get<std::uint32_t>() != kTag)
    throw std::runtime_error("RunResult message: unknown layout tag (not a RunResult of this navmc build)");
  RunResult run;
  in.get(run.seed);
  in.get(run.run_index);
  const auto status = in.get<std::int32_t>();
  if (status < static_cast<int>(RunStatus::kOk) || status > static_cast<int>(RunStatus::kFailed))
    throw std::runtime_error(fmt::format("RunResult message: status {} is not a RunStatus", status));
  run.status = static_cast<RunStatus>(status);
  run.reason = in.get_string();
  run.large_error = in.get<std::uint8_t>() != 0;
  in.get(run.large_error_time);
  run.n_states = in.get<std::int32_t>();
  run.records.resize(in.get_count(sizeof(double) * 8));
  for (EpochRecord& r : run.records) get_record(in, r);
  run.covariances.resize(in.get_count(2 * sizeof(std::int64_t)));
  for (RecordCov& p : run.covariances) in.get_sized(p);
  in.get(run.gps_epochs);
  in.get(run.updates);
  in.get(run.measurements);
  in.get(run.rejected);
  run.min_satellites = in.get<std::int32_t>();
  run.max_satellites = in.get<std::int32_t>();
  in.get(run.mean_satellites);
  in.get(run.wall_time_s);
  for (WhitenessSums& s : run.whiteness) {
    in.get(s.lag_sum);
    in.get(s.lag_count);
    in.get(s.sq_sum);
    in.get(s.sq_count);
  }
  in.get(run.denial_start);
  in.get(run.denial_end);
  if (!in.at_end()) throw std::runtime_error("RunResult message: bytes left after the run");
  return run;
}

}  // namespace navmc::mc
