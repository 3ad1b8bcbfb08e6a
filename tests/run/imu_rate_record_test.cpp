// Records at IMU steps (`record.every_n_imu_steps`): a 10 s run recorded at every IMU step has
// 10 f_imu + 1 records; at the GPS epochs they equal the GPS-rate recording bit for bit (recording
// never feeds back into the run); between GPS epochs there is no NIS and the truth clock is the
// last epoch's propagated with its drift. Bad values are refused naming the key.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>

#include "navmc/config/toml_table.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

namespace navmc {
namespace {

const std::string kDataDir = std::string(NAVMC_SOURCE_DIR) + "/tests/data";

// 10 s straight flight, 100 Hz IMU, 10 Hz GPS; `record` is the body of [record].
std::string scenario_text(const std::string& coupling, const std::string& record,
                          const std::string& filter_extra = "") {
  return "name = \"imu-rate-record\"\nseed = 77\n[imu]\nrate_hz = 100\ngrade = \"tactical\"\n"
         "[trajectory]\nstart_lat_deg = 48.0\nstart_lon_deg = 11.0\nstart_height_m = 800\nspeed_mps = 100\n"
         "heading_deg = 45\n[[trajectory.segment]]\nkind = \"straight\"\nduration_s = 10\n"
         "[gnss]\ngps_rate_hz = 10\n[filter]\ncoupling = \"" + coupling + "\"\n" + filter_extra +
         "[record]\nfull_covariance = true\n" + record;
}

RunResult run(const std::string& text) {
  const PreparedScenario prep = prepare_scenario(parse_scenario_string(text, "imu-rate.toml", kDataDir));
  RunResult r = run_single(prep, 3);
  EXPECT_EQ(r.status, RunStatus::kOk) << r.reason;
  return r;
}

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <class M>
bool same(const M& a, const M& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same(a.data()[i], b.data()[i])) return false;
  return true;
}

template <std::size_t N>
bool same(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

void expect_same_record(const EpochRecord& a, const EpochRecord& b) {
  EXPECT_TRUE(same(a.t, b.t));
  EXPECT_TRUE(same(a.error, b.error));
  EXPECT_TRUE(same(a.sigma, b.sigma));
  EXPECT_TRUE(same(a.nees, b.nees));
  EXPECT_EQ(a.nees_dof, b.nees_dof);
  EXPECT_TRUE(same(a.block_nees, b.block_nees));
  EXPECT_TRUE(same(a.nis, b.nis));
  EXPECT_EQ(a.nis_dof, b.nis_dof);
  EXPECT_EQ(a.n_satellites, b.n_satellites);
  EXPECT_EQ(a.n_rejected, b.n_rejected);
  EXPECT_EQ(a.events, b.events);
  EXPECT_TRUE(same(a.pos_error_ned, b.pos_error_ned));
  EXPECT_TRUE(same(a.vel_error_ned, b.vel_error_ned));
  EXPECT_TRUE(same(a.att_error_rpy_deg, b.att_error_rpy_deg));
  EXPECT_TRUE(same(a.att_error_ned_deg, b.att_error_ned_deg));
  ASSERT_EQ(a.innovations.size(), b.innovations.size());
  for (std::size_t i = 0; i < a.innovations.size(); ++i) {
    EXPECT_EQ(a.innovations[i].prn, b.innovations[i].prn);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.innovations[i].normalized),
              std::bit_cast<std::uint32_t>(b.innovations[i].normalized));
    EXPECT_EQ(a.innovations[i].accepted, b.innovations[i].accepted);
  }
  EXPECT_TRUE(same(a.truth_states, b.truth_states));
  EXPECT_TRUE(same(a.estimate_states, b.estimate_states));
}

class ImuRateRecord : public ::testing::TestWithParam<const char*> {};

TEST_P(ImuRateRecord, EveryStepRecordedAndGpsEpochsBitwiseEqual) {
  const std::string coupling = GetParam();
  const RunResult gps = run(scenario_text(coupling, "every_n_gps_epochs = 1\n"));
  const RunResult imu = run(scenario_text(coupling, "every_n_imu_steps = 1\n"));
  constexpr int kPerGps = 10;  // 100 Hz IMU / 10 Hz GPS
  ASSERT_EQ(gps.records.size(), 101u);
  ASSERT_EQ(imu.records.size(), 10u * 100u + 1u);
  ASSERT_EQ(imu.covariances.size(), imu.records.size());
  EXPECT_EQ(imu.gps_epochs, gps.gps_epochs);
  EXPECT_EQ(imu.updates, gps.updates);
  for (std::size_t k = 0; k < imu.records.size(); ++k) {
    const EpochRecord& r = imu.records[k];
    EXPECT_NEAR(r.t, 0.01 * static_cast<double>(k), 1e-9);
    if (k % kPerGps == 0) {
      SCOPED_TRACE("GPS epoch record " + std::to_string(k));
      expect_same_record(r, gps.records[k / kPerGps]);
      EXPECT_TRUE(same(imu.covariances[k], gps.covariances[k / kPerGps]));
      continue;
    }
    // Between GPS epochs: no update, the last epoch's receiver state, the truth clock propagated.
    const EpochRecord& last = gps.records[k / kPerGps];
    EXPECT_EQ(r.nis_dof, 0);
    EXPECT_TRUE(r.innovations.empty());
    EXPECT_EQ(r.n_satellites, last.n_satellites);
    EXPECT_EQ(r.events, last.events);
    const double dt = r.t - last.t;
    EXPECT_DOUBLE_EQ(r.truth_states[kNavClockDrift], last.truth_states[kNavClockDrift]);
    EXPECT_NEAR(r.truth_states[kNavClockBias],
                last.truth_states[kNavClockBias] + last.truth_states[kNavClockDrift] * dt, 1e-9);
    EXPECT_TRUE(std::isfinite(r.nees));
    EXPECT_FALSE(same(r.error, last.error));  // the state moved on between epochs
  }
}

INSTANTIATE_TEST_SUITE_P(Couplings, ImuRateRecord, ::testing::Values("tight", "loose", "ins-only"));

TEST(ImuRateRecord, DecimatedStepsAndEnd) {
  // Every 7th step: 1000 / 7 -> records at k = 0, 7, ..., 994 and at the last sample (k = 1000).
  const RunResult r = run(scenario_text("tight", "every_n_imu_steps = 7\n"));
  ASSERT_EQ(r.records.size(), 1000u / 7u + 1u + 1u);
  EXPECT_NEAR(r.records[1].t, 0.07, 1e-9);
  EXPECT_NEAR(r.records.back().t, 10.0, 1e-9);
}

std::string parse_error(const std::string& text) {
  try {
    parse_scenario_string(text, "imu-rate.toml", kDataDir);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ImuRateRecord, BadValuesRefusedNamingTheKey) {
  for (const char* bad : {"every_n_imu_steps = 0\n", "every_n_imu_steps = -3\n", "every_n_imu_steps = 2.5\n",
                          "every_n_imu_steps = \"fast\"\n", "every_n_imu_steps = 4294967296\n"}) {
    const std::string msg = parse_error(scenario_text("tight", bad));
    EXPECT_NE(msg.find("record.every_n_imu_steps"), std::string::npos) << bad << " -> " << msg;
    EXPECT_NE(msg.find("imu-rate.toml"), std::string::npos) << msg;
  }
  const std::string both = parse_error(scenario_text("tight", "every_n_gps_epochs = 1\nevery_n_imu_steps = 1\n"));
  EXPECT_NE(both.find("every_n_imu_steps"), std::string::npos) << both;
  EXPECT_NE(both.find("every_n_gps_epochs"), std::string::npos) << both;
  // P propagated every 5 steps would be stale at the records between.
  const std::string stale =
      parse_error(scenario_text("tight", "every_n_imu_steps = 1\n", "covariance_interval_steps = 5\n"));
  EXPECT_NE(stale.find("record.every_n_imu_steps"), std::string::npos) << stale;
  EXPECT_NE(stale.find("covariance_interval_steps"), std::string::npos) << stale;
  EXPECT_EQ(parse_error(scenario_text("tight", "every_n_imu_steps = 3\n")), "");
}

}  // namespace
}  // namespace navmc
