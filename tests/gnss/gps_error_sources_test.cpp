#include "navmc/gnss/gps_error_sources.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/gnss_config_toml.hpp"
#include "navmc/gnss/gnss_simulator.hpp"
#include "navmc/units.hpp"

#include "gnss/gnss_test_util.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace navmc {
namespace {

TEST(GpsErrorSources, TableIsConsistent) {
  std::set<std::string> keys;
  std::set<NoiseSource> streams = {NoiseSource::kClock, NoiseSource::kGnssCode, NoiseSource::kGnssRate,
                                   NoiseSource::kGnssDropout, NoiseSource::kGnssSelection};
  for (const GpsErrorSourceSpec& e : kGpsErrorSources) {
    for (const char* k : {e.key, e.sigma_key, e.tau_key}) EXPECT_TRUE(keys.insert(k).second) << k;
    EXPECT_TRUE(std::string(e.sigma_key).ends_with("_m")) << e.sigma_key;  // unit suffix
    EXPECT_TRUE(std::string(e.tau_key).ends_with("_s")) << e.tau_key;
    EXPECT_TRUE(streams.insert(e.stream).second) << e.key << ": stream shared with another source";
    EXPECT_TRUE(e.pseudorange_sign == 1.0 || e.pseudorange_sign == -1.0) << e.key;
    EXPECT_EQ(GnssConfig{}.error(e.id).sigma, e.defaults.sigma) << e.key;
  }
  // The sum order is a permutation of the table, the pseudorange-shortening terms first.
  std::set<std::size_t> seen(kGpsErrorSumOrder.begin(), kGpsErrorSumOrder.end());
  EXPECT_EQ(seen.size(), kGpsErrorSourceCount);
  EXPECT_EQ(kGpsErrorSumOrder.front(), static_cast<std::size_t>(GpsErrorSource::kSatClock));
}

void expect_config_error(const std::string& text, const std::string& a, const std::string& b) {
  try {
    gnss_config_from_toml(TomlTable::parse_string(text, "bad.toml").table("gnss"));
    ADD_FAILURE() << "accepted: " << text;
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(a), std::string::npos) << m;
    EXPECT_NE(m.find(b), std::string::npos) << m;
  }
}

TEST(GpsErrorSources, EveryKeyIsReadAndValidatedWithFileAndLine) {
  for (const GpsErrorSourceSpec& e : kGpsErrorSources) {
    const std::string text = std::string("[gnss]\n") + e.key + " = false\n" + e.sigma_key + " = 1.25\n" +
                             e.tau_key + " = 77\n";
    const GnssConfig c = gnss_config_from_toml(TomlTable::parse_string(text, "ok.toml").table("gnss"));
    EXPECT_FALSE(c.error(e.id).enabled) << e.key;
    EXPECT_EQ(c.error(e.id).sigma, 1.25) << e.key;
    EXPECT_EQ(c.error(e.id).tau, 77.0) << e.key;
    for (const GpsErrorSourceSpec& other : kGpsErrorSources) {  // the others keep their defaults
      if (other.id != e.id) {
        EXPECT_EQ(c.error(other.id).tau, other.defaults.tau) << other.key;
      }
    }
    expect_config_error(std::string("[gnss]\n\n") + e.sigma_key + " = -1\n",
                        std::string("bad.toml:3: key 'gnss.") + e.sigma_key + "'", "must be >= 0 (m), got -1");
    expect_config_error(std::string("[gnss]\n") + e.tau_key + " = 0\n",
                        std::string("bad.toml:2: key 'gnss.") + e.tau_key + "'", "must be > 0 (s), got 0");
  }
}

TEST(GpsErrorSources, SlantSigmaFollowsTheMapping) {
  const GaussMarkovConfig gm{true, 2.0, 300.0};
  for (const GpsErrorSourceSpec& e : kGpsErrorSources) {  // F(90 deg) = 1 for every mapping
    const SlantGaussMarkov z = slant_gauss_markov(e.id, gm, units::kPi / 2.0);
    EXPECT_NEAR(z.sigma, 2.0, 1e-15) << e.key;
    EXPECT_EQ(z.tau, 300.0);
    EXPECT_TRUE(z.per_satellite);
    EXPECT_EQ(z.pseudorange_sign, e.pseudorange_sign);
    EXPECT_EQ(slant_gauss_markov(e.id, GaussMarkovConfig{false, 2.0, 300.0}, 0.3).sigma, 0.0) << e.key;
  }
  const double el = 10.0 * units::kDeg, c2 = std::pow(std::cos(el), 2);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kIono, gm, el).sigma, 2.0 / std::sqrt(1.0 - 0.899 * c2), 1e-14);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kTropo, gm, el).sigma, 2.0 / std::sqrt(1.0 - 0.998 * c2), 1e-13);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kSatClock, gm, el).sigma, 2.0, 1e-15);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kMultipath, gm, el).sigma, 2.0 / std::sin(el), 1e-13);
  // Multipath stops growing below 5 deg; at the horizon iono is 3.2x, tropo 22x the zenith value.
  const double mp5 = 2.0 / std::sin(5.0 * units::kDeg);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kMultipath, gm, 2.0 * units::kDeg).sigma, mp5, 1e-12);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kMultipath, gm, 0.0).sigma, mp5, 1e-12);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kIono, gm, 0.0).sigma, 2.0 / std::sqrt(0.101), 1e-12);
  EXPECT_NEAR(slant_gauss_markov(GpsErrorSource::kTropo, gm, 0.0).sigma, 2.0 / std::sqrt(0.002), 1e-10);
}

// The receiver's UERE is its tracking sigma plus exactly the slant sigmas slant_gauss_markov()
// gives, at every elevation (mask 0: multipath below its 5 deg floor included).
TEST(GpsErrorSources, UereIsTrackingPlusSlantSigmas) {
  GnssConfig cfg = test::quiet_config();
  cfg.elevation_mask = 0.0;
  cfg.reported_sigma = ReportedSigma::kUere;
  cfg.tracking.code_sigma = 0.7;
  double sigma = 0.5;
  for (GaussMarkovConfig& e : cfg.errors) e = {true, sigma += 0.3, 100.0};
  const Constellation con = make_gps24(cfg.start_time);
  int low = 0, n = 0;
  for (double lat = -80.0; lat <= 80.0; lat += 20.0) {
    GnssSimulator sim(cfg, con, 1, 0);
    for (const SatelliteObservation& o : sim.simulate_epoch(test::static_receiver(lat, 20.0, 100.0)).sats) {
      double var = 0.7 * 0.7;
      for (const GpsErrorSourceSpec& e : kGpsErrorSources) {
        var += std::pow(slant_gauss_markov(e.id, cfg.error(e.id), o.elevation).sigma, 2);
      }
      EXPECT_NEAR(o.sigma_pseudorange, std::sqrt(var), 1e-12 * o.sigma_pseudorange) << o.prn;
      EXPECT_EQ(o.sigma_pseudorange_tracking, 0.7) << o.prn;  // the tracking part alone
      low += o.elevation < 5.0 * units::kDeg;
      ++n;
    }
  }
  EXPECT_GT(n, 50);
  EXPECT_GT(low, 0);  // the multipath floor is exercised
}

// Each source alone: across runs, its slant error divided by slant_gauss_markov()'s sigma at the
// satellite's elevation is N(0, 1) at the first epoch (stationary start) and 60 s later (after
// 60 Gauss-Markov steps at 1 Hz). Satellites and runs are independent streams, so the sums of
// squares are chi2(n); bounds at 5e-5 per side (16 one-sided checks, family-wise < 2e-3).
TEST(GpsErrorSources, SimulatedErrorsHaveTheSlantSigma) {
  const Constellation c = make_gps24(GnssConfig{}.start_time);
  for (const GpsErrorSourceSpec& e : kGpsErrorSources) {
    GnssConfig cfg = test::quiet_config();
    cfg.rate_hz = 1.0;
    cfg.elevation_mask = 2.0 * units::kDeg;
    cfg.error(e.id) = {true, 1.5, 30.0};
    double ss[2] = {0.0, 0.0};
    int n[2] = {0, 0};
    for (std::uint32_t run = 0; run < 300; ++run) {
      GnssSimulator sim(cfg, c, 21, run);
      for (int i = 0; i < 2; ++i) {
        GnssEpochTruth tr;
        sim.simulate_epoch(test::static_receiver(-35.0, 150.0, 0.0, 60.0 * i), &tr);
        for (const SatelliteTruth& s : tr.sats) {
          ss[i] += std::pow(s.error(e.id) / slant_gauss_markov(e.id, cfg.error(e.id), s.elevation).sigma, 2);
          ++n[i];
        }
      }
    }
    for (int i = 0; i < 2; ++i) {
      const boost::math::chi_squared chi(n[i]);
      EXPECT_GT(ss[i], boost::math::quantile(chi, 5e-5)) << e.key << " epoch " << i;
      EXPECT_LT(ss[i], boost::math::quantile(chi, 1 - 5e-5)) << e.key << " epoch " << i;
    }
  }
}

}  // namespace
}  // namespace navmc
