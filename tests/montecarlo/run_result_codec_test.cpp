// run_result_codec (the MPI campaign's RunResult messages): every field of a RunResult, NaN
// payloads and signed zeros included, survives encode -> decode bitwise, for a synthetic run that
// sets every field and for a real run of ci-tiny; truncated, oversized and foreign messages are
// refused.
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/run_result_codec.hpp"
#include "navmc/run/single_run.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace navmc::mc {
namespace {

// Bitwise equality of trivially copyable values (NaN == NaN with the same payload, -0 != +0).
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <class M>
bool same_matrix(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

void expect_same(const EpochRecord& a, const EpochRecord& b) {
  EXPECT_TRUE(same_bits(a.t, b.t));
  EXPECT_TRUE(same_matrix(a.error, b.error));
  EXPECT_TRUE(same_matrix(a.sigma, b.sigma));
  EXPECT_TRUE(same_bits(a.nees, b.nees));
  EXPECT_EQ(a.nees_dof, b.nees_dof);
  EXPECT_TRUE(same_matrix(a.block_nees, b.block_nees));  // size + used entries: the capacity past size() is uninitialised
  EXPECT_TRUE(same_bits(a.nis, b.nis));
  EXPECT_EQ(a.nis_dof, b.nis_dof);
  EXPECT_EQ(a.n_satellites, b.n_satellites);
  EXPECT_EQ(a.n_rejected, b.n_rejected);
  EXPECT_EQ(a.events, b.events);
  EXPECT_TRUE(same_matrix(a.pos_error_ned, b.pos_error_ned));
  EXPECT_TRUE(same_matrix(a.vel_error_ned, b.vel_error_ned));
  EXPECT_TRUE(same_matrix(a.att_error_rpy_deg, b.att_error_rpy_deg));
  EXPECT_TRUE(same_matrix(a.att_error_ned_deg, b.att_error_ned_deg));
  ASSERT_EQ(a.innovations.size(), b.innovations.size());
  for (std::size_t i = 0; i < a.innovations.size(); ++i) {
    EXPECT_EQ(a.innovations[i].prn, b.innovations[i].prn);
    EXPECT_EQ(a.innovations[i].kind, b.innovations[i].kind);
    EXPECT_TRUE(same_bits(a.innovations[i].normalized, b.innovations[i].normalized));
    EXPECT_EQ(a.innovations[i].accepted, b.innovations[i].accepted);
  }
  EXPECT_TRUE(same_bits(a.truth_states, b.truth_states));
  EXPECT_TRUE(same_bits(a.estimate_states, b.estimate_states));
}

void expect_same(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.run_index, b.run_index);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.large_error, b.large_error);
  EXPECT_TRUE(same_bits(a.large_error_time, b.large_error_time));
  EXPECT_EQ(a.n_states, b.n_states);
  ASSERT_EQ(a.records.size(), b.records.size());
  for (std::size_t k = 0; k < a.records.size(); ++k) expect_same(a.records[k], b.records[k]);
  ASSERT_EQ(a.covariances.size(), b.covariances.size());
  for (std::size_t k = 0; k < a.covariances.size(); ++k) EXPECT_TRUE(same_matrix(a.covariances[k], b.covariances[k]));
  EXPECT_EQ(a.gps_epochs, b.gps_epochs);
  EXPECT_EQ(a.updates, b.updates);
  EXPECT_EQ(a.measurements, b.measurements);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.min_satellites, b.min_satellites);
  EXPECT_EQ(a.max_satellites, b.max_satellites);
  EXPECT_TRUE(same_bits(a.mean_satellites, b.mean_satellites));
  EXPECT_TRUE(same_bits(a.wall_time_s, b.wall_time_s));
  for (std::size_t k = 0; k < a.whiteness.size(); ++k) {
    EXPECT_TRUE(same_bits(a.whiteness[k].lag_sum, b.whiteness[k].lag_sum));
    EXPECT_TRUE(same_bits(a.whiteness[k].lag_count, b.whiteness[k].lag_count));
    EXPECT_TRUE(same_bits(a.whiteness[k].sq_sum, b.whiteness[k].sq_sum));
    EXPECT_EQ(a.whiteness[k].sq_count, b.whiteness[k].sq_count);
  }
  EXPECT_TRUE(same_bits(a.denial_start, b.denial_start));
  EXPECT_TRUE(same_bits(a.denial_end, b.denial_end));
}

// Distinct values in every field, so a field dropped, swapped or defaulted on decode shows.
RunResult synthetic() {
  const double payload_nan = std::bit_cast<double>(std::uint64_t{0x7ff8dead0000beefULL});
  RunResult r;
  r.seed = 0x0123456789abcdefULL;
  r.run_index = 4000000001u;
  r.status = RunStatus::kDiverged;
  r.reason = std::string("position sigma > 1e6 m\0with a NUL", 33);
  r.large_error = true;
  r.large_error_time = 12.5;
  r.n_states = 15;
  double v = 0.25;
  for (int k = 0; k < 3; ++k) {
    EpochRecord e;
    e.t = k + 0.1;
    for (int i = 0; i < state::kNx; ++i) {
      e.error[i] = (v += 1.0);
      e.sigma[i] = -(v += 1.0);
    }
    e.sigma[state::kNx - 1] = payload_nan;
    e.error[0] = -0.0;
    e.nees = v += 1.0;
    e.nees_dof = 15 + k;
    for (double& b : e.block_nees) b = (v += 1.0);
    e.nis = v += 1.0;
    e.nis_dof = 7 + k;
    e.n_satellites = 9 + k;
    e.n_rejected = 1 + k;
    e.events = 0x80000005u + static_cast<std::uint32_t>(k);
    e.pos_error_ned = {v + 1, v + 2, v + 3};
    e.vel_error_ned = {v + 4, v + 5, v + 6};
    e.att_error_rpy_deg = {v + 7, v + 8, -180.0};
    e.att_error_ned_deg = {v + 9, -v, 0.5};
    for (int s = 0; s < k + 1; ++s)
      e.innovations.push_back({s + 3, s % 2 ? filter::MeasurementKind::kPseudorangeRate : filter::MeasurementKind::kPosition,
                               static_cast<float>(-1.5 * s), s != 1});
    for (double& x : e.truth_states) x = (v += 1.0);
    e.estimate_states[2] = v += 1.0;  // the rest stay NaN (not computed)
    r.records.push_back(e);
    state::StateCov p;
    for (int i = 0; i < p.size(); ++i) p.data()[i] = (v += 0.5);
    r.covariances.push_back(p);
  }
  r.gps_epochs = 1LL << 40;
  r.updates = 3;
  r.measurements = 5;
  r.rejected = 7;
  r.min_satellites = 4;
  r.max_satellites = 12;
  r.mean_satellites = 8.75;
  r.wall_time_s = 0.125;
  for (std::size_t k = 0; k < r.whiteness.size(); ++k) {
    for (double& x : r.whiteness[k].lag_sum) x = (v += 1.0);
    for (std::int64_t& n : r.whiteness[k].lag_count) n = static_cast<std::int64_t>(v);
    r.whiteness[k].sq_sum = v += 1.0;
    r.whiteness[k].sq_count = static_cast<std::int64_t>(k) + 11;
  }
  r.denial_start = 10.0;
  r.denial_end = payload_nan;
  return r;
}

TEST(RunResultCodec, EveryFieldOfASyntheticRunRoundTripsBitwise) {
  const RunResult r = synthetic();
  const std::string bytes = encode_run_result(r);
  const RunResult back = decode_run_result(bytes);
  expect_same(r, back);
  EXPECT_EQ(encode_run_result(back), bytes);
}

TEST(RunResultCodec, ARealRunRoundTripsBitwise) {
  const std::string path = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";
  const Campaign c = parse_campaign_file(path);
  ASSERT_FALSE(c.cells.empty());
  const PreparedScenario prepared = prepare_scenario(c.cells[0].scenario);
  const RunResult r = run_single(prepared, 1);
  ASSERT_FALSE(r.records.empty());
  ASSERT_FALSE(r.covariances.empty());  // ci-tiny stores the full covariance
  const RunResult back = decode_run_result(encode_run_result(r));
  expect_same(r, back);
}

TEST(RunResultCodec, TruncatedOversizedAndForeignMessagesAreRefused) {
  const std::string bytes = encode_run_result(synthetic());
  for (std::size_t n : {std::size_t{0}, std::size_t{3}, std::size_t{40}, bytes.size() / 2, bytes.size() - 1})
    EXPECT_THROW(decode_run_result(std::string_view(bytes).substr(0, n)), std::runtime_error) << n << " bytes";
  EXPECT_THROW(decode_run_result(bytes + "x"), std::runtime_error);
  std::string foreign = bytes;
  foreign[0] ^= 0x01;
  EXPECT_THROW(decode_run_result(foreign), std::runtime_error);
}

}  // namespace
}  // namespace navmc::mc
