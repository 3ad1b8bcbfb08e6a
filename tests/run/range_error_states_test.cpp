// Per-satellite range-error states against the simulator's truth: with the realistic correlated
// GPS errors (iono, tropo, satellite clock, multipath at their defaults) the augmented filter's
// range-error estimates agree with the simulated Gauss-Markov values within their covariance,
// and the [filter] keys that switch them on behave as documented.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "navmc/config/toml_table.hpp"
#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/random/philox_stream.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

namespace navmc {
namespace {

const std::string kSource = NAVMC_SOURCE_DIR;

std::string scenario(const std::string& filter_extra) {
  return "name = \"range\"\nseed = 11\n[imu]\nrate_hz = 100\ngrade_file = \"matched-mems.toml\"\n"
         "[trajectory]\nstart_lat_deg = 48\nstart_lon_deg = 11\nstart_height_m = 800\nspeed_mps = 80\n"
         "heading_deg = 10\n[[trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 2\nduration_s = 60\n"
         "[[trajectory.segment]]\nkind = \"straight\"\nduration_s = 60\n"
         "[gnss]\ngps_rate_hz = 2\ntracking_noise_model = \"constant\"\ncode_sigma_m = 0.5\n"
         "rate_sigma_mps = 0.05\nclock_initial_bias_sigma_m = 10\nclock_initial_drift_sigma_mps = 0.1\n"
         "[filter]\ncoupling = \"tight\"\nposition_sigma_m = 3\nvelocity_sigma_mps = 0.1\n"
         "attitude_sigma_deg = 0.5\n" + filter_extra;
}

Scenario parse(const std::string& text) {
  return parse_scenario_string(text, "range.toml", kSource + "/montecarlo/grades");
}

TEST(RangeErrorStates, KeysMatchTheGnssSourcesAndChooseTrackingSigma) {
  const Scenario s = parse(scenario("states = [\"range_errors\"]\nrange_error_hold_s = 120\n"));
  ASSERT_TRUE(s.filter.range_errors.estimated);
  EXPECT_EQ(s.filter.range_errors.source_count(), 4);
  EXPECT_DOUBLE_EQ(s.filter.range_errors.hold_s, 120.0);
  EXPECT_TRUE(s.filter.range_errors.sources[0] == s.gnss.error(GpsErrorSource::kIono));
  EXPECT_EQ(s.filter.measurement_sigma, filter::MeasurementSigma::kTracking);
  const Scenario r = parse(scenario("states = [\"range_errors\"]\nmeasurement_sigma = \"receiver\"\n"));
  EXPECT_EQ(r.filter.measurement_sigma, filter::MeasurementSigma::kReceiver);
  try {
    parse(scenario("range_error_hold_s = 10\n"));
    ADD_FAILURE() << "range_error_hold_s without range_errors must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("range_error_hold_s"), std::string::npos) << e.what();
  }
}

// NEES of the range-error block against the simulator's configured-unit truth at three epochs of
// one run. For a consistent filter each is chi-square(m), m = states in the block; the three
// bands are two-sided at total probability 0.003 (Bonferroni, 0.001 each).
TEST(RangeErrorStates, EstimatesAgreeWithTheSimulatedTruth) {
  const PreparedScenario p = prepare_scenario(parse(scenario("states = [\"range_errors\"]\n")));
  const Scenario& sc = p.scenario;
  const EarthModel& earth = EarthModel::wgs84();
  ImuSimulator imu(sc.imu, sc.seed, 0);
  GnssSimulator gnss(sc.gnss, p.constellation, sc.seed, 0, earth);
  GnssEpoch epoch;
  GnssEpochTruth truth;
  gnss.simulate_epoch(p.truth.states[0], epoch, &truth);
  // Initial estimate = truth + a draw from the core P0 (range states start at 0 = their mean).
  const filter::AugMat P0 = filter::AugmentedTcEkf::initial_covariance(sc.filter);
  const Eigen::MatrixXd L = Eigen::MatrixXd(P0).llt().matrixL();
  const PhiloxStream z(sc.seed, 0, NoiseSource::kInitialError);
  Eigen::VectorXd d(P0.rows());
  for (int i = 0; i < d.size(); ++i) d(i) = z.normal(static_cast<std::uint64_t>(i));
  const Eigen::VectorXd dx = L * d;
  NavState nav0 = p.truth.states[0];
  nav0.r_eb_e += dx.segment<3>(state::kPos);
  nav0.v_eb_e += dx.segment<3>(state::kVel);
  filter::AugmentedTcEkf ekf(sc.filter, earth, nav0, {}, {truth.clock_bias + dx(15), truth.clock_drift + dx(16)},
                             {}, P0);
  std::vector<double> nees;
  std::vector<int> dof;
  const int per_gps = p.imu_per_gps;
  for (std::size_t k = 0;; ++k) {
    if (k % static_cast<std::size_t>(per_gps) == 0) {
      if (k > 0) gnss.simulate_epoch(p.truth.states[k], epoch, &truth);
      const filter::UpdateResult u = ekf.update(epoch);
      ASSERT_TRUE(u.health.ok()) << u.health.reason;
      const double t = p.truth.states[k].t;
      if (t == 40.0 || t == 80.0 || t == 119.0) {
        // e = r_hat - r over every (tracked satellite, source) with states.
        std::vector<int> idx;
        std::vector<double> err;
        // The states must be informative too (a filter that never updates them keeps its
        // stationary prior and would pass the NEES band): the variance of each satellite's total
        // slant error h_r r, against its prior sum of h_r^2 sigma^2.
        double post = 0.0, prior = 0.0;
        for (const SatelliteTruth& s : truth.sats) {
          if (s.status != SatelliteStatus::kTracked) continue;
          for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
            const int j = ekf.joint_index(s.prn, static_cast<GpsErrorSource>(e));
            double est = 0.0, sig = 0.0;
            if (j < 0 || !ekf.range_error(s.prn, static_cast<GpsErrorSource>(e), est, sig)) continue;
            idx.push_back(j);
            err.push_back(est - s.errors_configured[e]);
          }
        }
        ASSERT_GE(idx.size(), 16u) << "t = " << t;
        const Eigen::MatrixXd J = ekf.joint_covariance();
        for (const SatelliteTruth& s : truth.sats) {
          if (s.status != SatelliteStatus::kTracked) continue;
          Eigen::VectorXd h = Eigen::VectorXd::Zero(J.rows());
          double pr = 0.0;
          for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
            const int j = ekf.joint_index(s.prn, static_cast<GpsErrorSource>(e));
            if (j < 0 || s.errors_configured[e] == 0.0) continue;
            h(j) = kGpsErrorSources[e].pseudorange_sign * s.errors[e] / s.errors_configured[e];  // sign F(el)
            pr += h(j) * h(j) * sc.filter.range_errors.sources[e].sigma * sc.filter.range_errors.sources[e].sigma;
          }
          post += h.dot(J * h);
          prior += pr;
        }
        std::printf("t = %.0f s: total slant-error variance posterior / prior %.3f\n", t, post / prior);
        EXPECT_LT(post / prior, 0.5) << "t = " << t;
        const int m = static_cast<int>(idx.size());
        Eigen::MatrixXd Pm(m, m);
        Eigen::VectorXd em(m);
        for (int a = 0; a < m; ++a) {
          em(a) = err[static_cast<std::size_t>(a)];
          for (int b = 0; b < m; ++b) Pm(a, b) = J(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
        }
        nees.push_back(em.dot(Pm.llt().solve(em)));
        dof.push_back(m);
      }
    }
    if (k + 1 >= p.truth.states.size()) break;
    ekf.propagate(imu.measure(p.truth.imu[k]));
  }
  ASSERT_EQ(nees.size(), 3u);
  for (std::size_t i = 0; i < nees.size(); ++i) {
    const boost::math::chi_squared chi(dof[i]);
    const double lo = boost::math::quantile(chi, 0.0005), hi = boost::math::quantile(chi, 0.9995);
    std::printf("range-error NEES %.2f, dof %d, band [%.2f, %.2f]\n", nees[i], dof[i], lo, hi);
    EXPECT_GT(nees[i], lo);
    EXPECT_LT(nees[i], hi);
  }
}

TEST(RangeErrorStates, RunEngineRunsThem) {
  const PreparedScenario p = prepare_scenario(parse(scenario("states = [\"range_errors\", \"scale_factors\"]\n"
                                                              "accel_scale_factor_sigma_ppm = 100\n"
                                                              "gyro_scale_factor_sigma_ppm = 100\n")));
  const RunResult r = run_single(p, 0);
  ASSERT_EQ(r.status, RunStatus::kOk) << r.reason;
  // Recorded: the 17 base states and the 6 scale factors; the range errors are nuisance states.
  EXPECT_EQ(r.n_states, 23);
  EXPECT_EQ(r.records.back().error.size(), 23);
  EXPECT_TRUE(std::isfinite(r.records.back().nees));
}

}  // namespace
}  // namespace navmc
