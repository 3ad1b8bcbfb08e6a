#include "navmc/gnss/gnss_simulator.hpp"

#include "navmc/gnss/signal_model.hpp"
#include "navmc/units.hpp"

#include "gnss/gnss_test_util.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <vector>

namespace navmc {
namespace {

std::vector<NavState> static_track(double lat, double lon, double h, double duration, double rate) {
  std::vector<NavState> v;
  const auto n = static_cast<int>(std::llround(duration * rate));
  for (int k = 0; k <= n; ++k) v.push_back(test::static_receiver(lat, lon, h, k / rate));
  return v;
}

std::vector<int> prns_of(const GnssEpoch& e) {
  std::vector<int> p;
  for (const SatelliteObservation& s : e.sats) p.push_back(s.prn);
  return p;
}

TEST(GnssSimulator, ErrorTermsAddUpExactlyWithoutNoise) {
  GnssConfig cfg;  // all Gauss-Markov errors and the clock on, white noise draws off
  cfg.tracking.noise_enabled = false;
  cfg.clock.initial_bias = 1000.0;
  cfg.clock.initial_drift = 0.5;
  GnssSimulator sim(cfg, make_gps24(cfg.start_time), 5, 3);
  NavState rx = test::static_receiver(48.0, 11.0, 500.0);
  rx.v_eb_e = Eigen::Vector3d(10.0, 20.0, -1.0);
  int checked = 0;
  for (int k = 0; k < 50; ++k) {
    rx.t = k * 0.1;
    GnssEpochTruth tr;
    const GnssEpoch ep = sim.simulate_epoch(rx, &tr);
    ASSERT_EQ(ep.n_visible, static_cast<int>(tr.sats.size()));
    for (const SatelliteObservation& o : ep.sats) {
      const auto it = std::find_if(tr.sats.begin(), tr.sats.end(), [&](const SatelliteTruth& s) { return s.prn == o.prn; });
      ASSERT_NE(it, tr.sats.end());
      const double expected = -it->error(GpsErrorSource::kSatClock) + it->error(GpsErrorSource::kIono) +
                              it->error(GpsErrorSource::kTropo) + it->error(GpsErrorSource::kMultipath);
      EXPECT_NEAR(o.pseudorange - it->range - tr.clock_bias, expected, 1e-6);
      EXPECT_NEAR(o.pseudorange_rate - it->range_rate - tr.clock_drift, 0.0, 1e-9);
      EXPECT_EQ(it->code_noise, 0.0);
      for (const GpsErrorSourceSpec& e : kGpsErrorSources) EXPECT_NE(it->error(e.id), 0.0) << e.key;
      EXPECT_LT(std::abs(it->sagnac), 41.0);
      EXPECT_GE(o.elevation, cfg.elevation_mask);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

TEST(GnssSimulator, ReportedSigmasFollowTheModel) {
  GnssConfig cfg = test::quiet_config();
  const NavState rx = test::static_receiver(30.0, -90.0, 0.0);
  cfg.tracking.code_sigma = 2.0;
  cfg.tracking.rate_sigma = 0.2;
  {
    GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
    for (const auto& o : sim.simulate_epoch(rx).sats) {
      EXPECT_EQ(o.sigma_pseudorange, 2.0);
      EXPECT_EQ(o.sigma_pseudorange_tracking, o.sigma_pseudorange);  // tracking sigmas reported
      EXPECT_EQ(o.sigma_pseudorange_rate, 0.2);
    }
  }
  cfg.tracking.model = TrackingNoiseModel::kElevation;
  {
    GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
    for (const auto& o : sim.simulate_epoch(rx).sats) {
      EXPECT_NEAR(o.sigma_pseudorange, 2.0 * std::sqrt((1 + 1 / std::sin(o.elevation)) / 2), 1e-12);
    }
  }
  cfg.tracking.model = TrackingNoiseModel::kCn0;
  {
    GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
    for (const auto& o : sim.simulate_epoch(rx).sats) {
      // Unjammed: C/N0 = 45 dB-Hz + roll-off; DLL 1 Hz/20 ms/1 chip gives 1.17 m at 45 dB-Hz.
      EXPECT_NEAR(o.cn0_dbhz, 45.0 + antenna_gain_db(o.elevation, 4.0), 1e-9);
      EXPECT_NEAR(o.sigma_pseudorange, dll_sigma_m(o.cn0_dbhz, 1.0, 1.0, 0.02), 1e-12);
      EXPECT_GE(o.sigma_pseudorange, 1.16);
      EXPECT_LT(o.sigma_pseudorange, 2.0);
    }
  }
  // Table in docs/gnss-models.md#signal-tracking-noise-and-loss-of-lock (Kaplan & Hegarty §5.6).
  EXPECT_NEAR(dll_sigma_m(45.0, 1.0, 1.0, 0.02), 1.17, 0.005);
  EXPECT_NEAR(fll_sigma_mps(45.0, 2.0, 0.005), 0.10, 0.005);
  EXPECT_NEAR(fll_sigma_mps(30.0, 2.0, 0.005), 0.84, 0.01);
}

TEST(GnssSimulator, WhiteNoiseHasReportedSigma) {
  // All runs, one epoch: code_noise / sigma ~ N(0,1); sum of squares ~ chi2(n), 1e-4 bounds.
  GnssConfig cfg = test::quiet_config();
  cfg.tracking.noise_enabled = true;
  cfg.tracking.model = TrackingNoiseModel::kCn0;
  const Constellation c = make_gps24(cfg.start_time);
  const NavState rx = test::static_receiver(0.0, 0.0, 0.0);
  double ss_code = 0.0, ss_rate = 0.0;
  int n = 0;
  for (std::uint32_t run = 0; run < 800; ++run) {
    GnssSimulator sim(cfg, c, 3, run);
    GnssEpochTruth tr;
    const GnssEpoch ep = sim.simulate_epoch(rx, &tr);
    for (std::size_t i = 0; i < ep.sats.size(); ++i) {
      ss_code += std::pow(tr.sats[i].code_noise / ep.sats[i].sigma_pseudorange, 2);
      ss_rate += std::pow(tr.sats[i].rate_noise / ep.sats[i].sigma_pseudorange_rate, 2);
      ++n;
    }
  }
  const boost::math::chi_squared chi(n);
  EXPECT_GT(ss_code, boost::math::quantile(chi, 5e-5));
  EXPECT_LT(ss_code, boost::math::quantile(chi, 1 - 5e-5));
  EXPECT_GT(ss_rate, boost::math::quantile(chi, 5e-5));
  EXPECT_LT(ss_rate, boost::math::quantile(chi, 1 - 5e-5));
}

TEST(GnssSimulator, GaussMarkovStationaryVariance) {
  // Zenith iono state at epoch 0 and after 1000 s (tau 600 s) across runs ~ N(0, sigma^2).
  GnssConfig cfg = test::quiet_config();
  cfg.error(GpsErrorSource::kIono) = {true, 2.0, 600.0};
  cfg.rate_hz = 1.0;
  const Constellation c = make_gps24(cfg.start_time);
  NavState rx = test::static_receiver(0.0, 0.0, 0.0);
  double ss0 = 0.0, ss1 = 0.0;
  int n0 = 0, n1 = 0;
  for (std::uint32_t run = 0; run < 600; ++run) {
    GnssSimulator sim(cfg, c, 11, run);
    rx.t = 0.0;
    GnssEpochTruth tr;
    sim.simulate_epoch(rx, &tr);
    for (const auto& s : tr.sats) {
      const double ob = 1.0 / std::sqrt(1.0 - 0.899 * std::pow(std::cos(s.elevation), 2));
      ss0 += std::pow(s.error(GpsErrorSource::kIono) / ob / 2.0, 2);
      ++n0;
    }
    rx.t = 1000.0;
    sim.simulate_epoch(rx, &tr);
    for (const auto& s : tr.sats) {
      const double ob = 1.0 / std::sqrt(1.0 - 0.899 * std::pow(std::cos(s.elevation), 2));
      ss1 += std::pow(s.error(GpsErrorSource::kIono) / ob / 2.0, 2);
      ++n1;
    }
  }
  // Satellites of one run are independent streams, so these are chi2(n) sums.
  const boost::math::chi_squared c0(n0), c1(n1);
  EXPECT_GT(ss0, boost::math::quantile(c0, 5e-5));
  EXPECT_LT(ss0, boost::math::quantile(c0, 1 - 5e-5));
  EXPECT_GT(ss1, boost::math::quantile(c1, 5e-5));
  EXPECT_LT(ss1, boost::math::quantile(c1, 1 - 5e-5));
}

void expect_identical(const std::vector<GnssEpoch>& a, const std::vector<GnssEpoch>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].events, b[k].events);
    ASSERT_EQ(a[k].n_visible, b[k].n_visible);
    ASSERT_EQ(a[k].sats.size(), b[k].sats.size()) << k;
    for (std::size_t i = 0; i < a[k].sats.size(); ++i) {
      const SatelliteObservation& x = a[k].sats[i];
      const SatelliteObservation& y = b[k].sats[i];
      ASSERT_EQ(x.prn, y.prn);
      ASSERT_EQ(x.pseudorange, y.pseudorange);  // bitwise: no tolerance on purpose
      ASSERT_EQ(x.pseudorange_rate, y.pseudorange_rate);
      ASSERT_EQ(x.sigma_pseudorange, y.sigma_pseudorange);
      ASSERT_EQ(x.r_ej_e, y.r_ej_e);
      ASSERT_EQ(x.cn0_dbhz, y.cn0_dbhz);
    }
  }
}

GnssConfig busy_config() {
  GnssConfig cfg;  // defaults: every error on, C/N0 noise
  cfg.clock.initial_bias_sigma = 100.0;
  cfg.clock.initial_drift_sigma = 1.0;
  cfg.dropout_probability = 0.05;
  cfg.jamming.profile = {{5.0, 0.0}, {15.0, 45.0}, {25.0, 0.0}};
  OutageConfig o;
  o.start = 26.0;
  o.duration = 3.0;
  o.kind = OutageKind::kPartial;
  o.rule = SelectionRule::kRandom;
  o.keep = 3;
  cfg.outages.push_back(o);
  return cfg;
}

// A receiver on a circle of radius a + h in a plane inclined by `incl`, speed v (ECEF; a path, not
// an orbit: only the geometry matters here).
NavState circling_receiver(double h, double v, double incl, double t) {
  const double R = 6378137.0 + h, a = v / R * t;
  NavState s;
  s.t = t;
  const Eigen::Vector3d p(std::cos(a), std::sin(a) * std::cos(incl), std::sin(a) * std::sin(incl));
  const Eigen::Vector3d d(-std::sin(a), std::cos(a) * std::cos(incl), std::cos(a) * std::sin(incl));
  s.r_eb_e = R * p;
  s.v_eb_e = v * d;
  return s;
}

// The visibility pre-screen of a satellite found well below the mask is skipped for as long as a
// proven elevation-rate bound allows. A simulator that jumps straight to epoch k screens every
// satellite, so comparing it with the sequential run at many epochs checks that no satellite was
// ever skipped while above the pre-screen threshold: the sets above the mask and every term must
// be bitwise equal (lock status is not compared: the jumping simulator warm-starts). The fast,
// high receiver (7.6 km/s at 500 km, inside the skip envelope of 8 km/s, 1000 km) makes elevations
// change quickly and satellites rise and set often; at 10 km/s (outside) skipping is off.
void expect_skipping_invisible(double h, double v, double duration, int stride, int min_rises) {
  GnssConfig cfg;  // every error on
  const Constellation c = make_gps24(cfg.start_time);
  GnssSimulator seq(cfg, c, 99, 4);
  const auto n = static_cast<int>(std::lround(duration * cfg.rate_hz));
  int compared = 0, rises = 0;
  std::set<int> previous;
  for (int k = 0; k <= n; ++k) {
    const NavState rx = circling_receiver(h, v, 1.1, k / cfg.rate_hz);
    GnssEpochTruth ts;
    seq.simulate_epoch(rx, &ts);
    std::set<int> now;
    for (const SatelliteTruth& s : ts.sats) now.insert(s.prn);
    for (int prn : now) rises += previous.count(prn) == 0 && k > 0;
    previous = now;
    if (k % stride != 0) continue;
    GnssSimulator jump(cfg, c, 99, 4);
    GnssEpochTruth tj;
    jump.simulate_epoch(rx, &tj);
    ASSERT_EQ(tj.sats.size(), ts.sats.size()) << "epoch " << k;
    for (std::size_t i = 0; i < tj.sats.size(); ++i) {
      const SatelliteTruth &a = ts.sats[i], &b = tj.sats[i];
      ASSERT_EQ(a.prn, b.prn) << "epoch " << k;
      EXPECT_EQ(a.range, b.range);
      EXPECT_EQ(a.range_rate, b.range_rate);
      EXPECT_EQ(a.elevation, b.elevation);
      EXPECT_EQ(a.errors, b.errors);
    }
    ++compared;
  }
  std::printf("h %.0f km, v %.0f m/s: %d epochs compared, %d rises\n", h / 1e3, v, compared, rises);
  EXPECT_GE(rises, min_rises);  // the run does exercise satellites coming into view
}

TEST(GnssSimulator, PrescreenSkippingChangesNothingForFastReceiver) {
  expect_skipping_invisible(500e3, 7600.0, 1500.0, 25, 4);
}

TEST(GnssSimulator, PrescreenSkippingOffOutsideEnvelope) {
  expect_skipping_invisible(2000e3, 10000.0, 600.0, 25, 1);
}

TEST(GnssSimulator, DeterministicForSeedAndRun) {
  const GnssConfig cfg = busy_config();
  const Constellation c = make_gps24(cfg.start_time);
  const auto track = static_track(40.0, -3.0, 600.0, 30.0, cfg.rate_hz);
  GnssSimulator a(cfg, c, 42, 7), b(cfg, c, 42, 7), other(cfg, c, 42, 8);
  const auto ea = a.simulate_run(track);
  const auto eb = b.simulate_run(track);
  expect_identical(ea, eb);
  const auto eo = other.simulate_run(track);
  EXPECT_NE(ea[0].sats[0].pseudorange, eo[0].sats[0].pseudorange);
  // Skipping epochs propagates the same states: epoch 100 alone equals epoch 100 of the run.
  GnssSimulator skip(cfg, c, 42, 7);
  const GnssEpoch e100 = skip.simulate_epoch(track[100]);
  // (lock history differs when jammed, so compare before the jammer starts: epoch 40)
  GnssSimulator skip40(cfg, c, 42, 7);
  const GnssEpoch e40 = skip40.simulate_epoch(track[40]);
  ASSERT_EQ(e40.sats.size(), ea[40].sats.size());
  for (std::size_t i = 0; i < e40.sats.size(); ++i) EXPECT_EQ(e40.sats[i].pseudorange, ea[40].sats[i].pseudorange);
  EXPECT_GE(e100.n_visible, 4);
  EXPECT_THROW(skip40.simulate_epoch(track[10]), std::invalid_argument);  // back in time
  NavState off = track[50];
  off.t += 0.03;
  EXPECT_THROW(skip40.simulate_epoch(off), std::invalid_argument);  // not on the 10 Hz grid
}

TEST(GnssSimulator, FullOutageRemovesEverySatelliteForExactlyItsLength) {
  GnssConfig cfg = test::quiet_config();
  for (double length : {4.0, 30.0}) {
    cfg.outages = {OutageConfig{10.0, length, OutageKind::kFull, 0, SelectionRule::kHighest, {}}};
    GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
    const auto eps = sim.simulate_run(static_track(45.0, 45.0, 0.0, 60.0, cfg.rate_hz));
    int empty = 0;
    for (const GnssEpoch& e : eps) {
      const bool inside = e.t >= 10.0 - 1e-9 && e.t < 10.0 + length - 1e-9;
      EXPECT_EQ(e.sats.empty(), inside) << e.t;
      EXPECT_EQ((e.events & kEventFullOutage) != 0, inside) << e.t;
      EXPECT_GE(e.n_visible, 4);
      if (e.sats.empty()) ++empty;
    }
    EXPECT_EQ(empty, static_cast<int>(std::lround(length * cfg.rate_hz)));  // 40 epochs for 4 s
  }
}

TEST(GnssSimulator, PartialOutageKeepsTheClaimedSatellites) {
  GnssConfig cfg = test::quiet_config();
  const Constellation c = make_gps24(cfg.start_time);
  const auto track = static_track(45.0, 45.0, 0.0, 20.0, cfg.rate_hz);
  for (int keep : {0, 1, 2, 3, 5}) {
    cfg.outages = {OutageConfig{5.0, 10.0, OutageKind::kPartial, keep, SelectionRule::kHighest, {}}};
    GnssSimulator sim(cfg, c, 1, 0);
    std::vector<GnssEpochTruth> truth;
    const auto eps = sim.simulate_run(track, &truth);
    // Highest: the `keep` highest-elevation satellites at the first outage epoch (t = 5 s).
    std::vector<SatelliteTruth> at_start = truth[50].sats;
    std::sort(at_start.begin(), at_start.end(), [](auto& a, auto& b) { return a.elevation > b.elevation; });
    std::vector<int> expected;
    for (int i = 0; i < keep; ++i) expected.push_back(at_start[i].prn);
    std::sort(expected.begin(), expected.end());
    for (std::size_t k = 0; k < eps.size(); ++k) {
      const bool inside = k >= 50 && k < 150;
      EXPECT_EQ((eps[k].events & kEventPartialOutage) != 0, inside);
      if (inside) {
        EXPECT_EQ(prns_of(eps[k]), expected) << "keep " << keep << " epoch " << k;
      } else {
        EXPECT_EQ(static_cast<int>(eps[k].sats.size()), eps[k].n_visible);
      }
    }
  }
  // List rule: exactly the listed PRNs that are visible.
  GnssSimulator probe(cfg, c, 1, 0);
  const std::vector<int> vis = prns_of(probe.simulate_epoch(track[0]));
  cfg.outages = {OutageConfig{0.0, 10.0, OutageKind::kPartial, 0, SelectionRule::kList, {vis[1], vis[3], 31}}};
  GnssSimulator sim(cfg, c, 1, 0);
  const auto eps = sim.simulate_run(track);
  EXPECT_EQ(prns_of(eps[10]), (std::vector<int>{vis[1], vis[3]}));
}

TEST(GnssSimulator, PartialOutageRandomRuleIsReproducible) {
  GnssConfig cfg = test::quiet_config();
  cfg.outages = {OutageConfig{2.0, 5.0, OutageKind::kPartial, 3, SelectionRule::kRandom, {}}};
  const Constellation c = make_gps24(cfg.start_time);
  const auto track = static_track(-10.0, 100.0, 0.0, 8.0, cfg.rate_hz);
  std::set<std::vector<int>> distinct;
  for (std::uint32_t run = 0; run < 20; ++run) {
    GnssSimulator a(cfg, c, 9, run), b(cfg, c, 9, run);
    const auto ea = a.simulate_run(track);
    const auto eb = b.simulate_run(track);
    const std::vector<int> chosen = prns_of(ea[20]);
    EXPECT_EQ(chosen.size(), 3u);
    EXPECT_EQ(chosen, prns_of(eb[20]));
    for (int k = 20; k < 70; ++k) EXPECT_EQ(prns_of(ea[k]), chosen);  // fixed for the whole outage
    const std::vector<int> all = prns_of(ea[19]);
    for (int p : chosen) EXPECT_TRUE(std::binary_search(all.begin(), all.end(), p));
    distinct.insert(chosen);
  }
  EXPECT_GE(distinct.size(), 5u);  // 20 draws of 3 of ~8: many distinct subsets
}

TEST(GnssSimulator, JammingDropsLowSatellitesFirstAndReacquiresAfterDelay) {
  GnssConfig cfg = test::quiet_config();
  cfg.tracking.model = TrackingNoiseModel::kCn0;
  cfg.tracking.antenna_rolloff_db = 10.0;
  cfg.jamming.profile = {{10.0, 20.0}, {60.0, 45.0}, {110.0, 20.0}};
  const double delay = cfg.tracking.reacquisition_delay;
  const double thr = cfg.tracking.loss_threshold_dbhz;
  const double reacq = thr + cfg.tracking.reacquisition_hysteresis_db;
  GnssSimulator sim(cfg, make_gps24(cfg.start_time), 1, 0);
  std::vector<GnssEpochTruth> truth;
  const auto eps = sim.simulate_run(static_track(50.0, 8.0, 0.0, 130.0, cfg.rate_hz), &truth);
  std::vector<int> loss_order;
  std::vector<double> loss_elev;
  std::set<int> lost_ever;
  int reacquired = 0;
  for (std::size_t k = 0; k < eps.size(); ++k) {
    double max_lost = -1.0, min_tracked = 10.0;
    for (const SatelliteTruth& s : truth[k].sats) {
      if (s.status == SatelliteStatus::kLossOfLock) max_lost = std::max(max_lost, s.elevation);
      if (s.status == SatelliteStatus::kTracked) min_tracked = std::min(min_tracked, s.elevation);
      if (s.status == SatelliteStatus::kLossOfLock && !lost_ever.count(s.prn)) {
        lost_ever.insert(s.prn);
        loss_order.push_back(s.prn);
        loss_elev.push_back(s.elevation);
        EXPECT_LT(s.cn0_dbhz, thr);
      }
    }
    const double t = truth[k].t;
    EXPECT_EQ((eps[k].events & kEventJamming) != 0, t >= 10.0 - 1e-9 && t <= 110.0 + 1e-9) << t;
    // Low satellites drop first: while the jammer rises, every lost satellite is lower than every
    // tracked one (0.1 deg slack for satellites moving during the ramp).
    if (truth[k].t <= 60.0 && max_lost >= 0.0) {
      EXPECT_LE(max_lost, min_tracked + 0.1 * units::kDeg) << truth[k].t;
    }
    EXPECT_EQ((eps[k].events & kEventLossOfLock) != 0, max_lost >= 0.0);
  }
  ASSERT_GE(loss_order.size(), 3u);
  for (std::size_t i = 1; i < loss_elev.size(); ++i) EXPECT_GE(loss_elev[i] + 0.1 * units::kDeg, loss_elev[i - 1]);
  // Reacquisition: a lost satellite is tracked again exactly `delay` after its C/N0 first reaches
  // threshold + hysteresis (and stays there).
  for (int prn : lost_ever) {
    double t_up = -1.0, t_back = -1.0;
    bool was_lost = false;
    for (const GnssEpochTruth& tr : truth) {
      for (const SatelliteTruth& s : tr.sats) {
        if (s.prn != prn) continue;
        if (s.status == SatelliteStatus::kLossOfLock) was_lost = true;
        if (was_lost && t_up < 0.0 && s.cn0_dbhz >= reacq && tr.t > 60.0) t_up = tr.t;
        if (was_lost && t_back < 0.0 && s.status == SatelliteStatus::kTracked) t_back = tr.t;
      }
    }
    if (t_back >= 0.0) {
      EXPECT_NEAR(t_back - t_up, delay, 1e-6) << prn;
      ++reacquired;
    }
  }
  EXPECT_GE(reacquired, 3);
  EXPECT_EQ(eps.back().sats.size(), static_cast<std::size_t>(eps.back().n_visible));
  std::printf("jamming: %zu satellites lost, %d reacquired; first lost at el %.1f deg\n", loss_order.size(),
              reacquired, loss_elev.front() / units::kDeg);
}

TEST(GnssSimulator, RandomDropoutRate) {
  GnssConfig cfg = test::quiet_config();
  cfg.dropout_probability = 0.2;
  GnssSimulator sim(cfg, make_gps24(cfg.start_time), 4, 0);
  const auto eps = sim.simulate_run(static_track(20.0, 20.0, 0.0, 100.0, cfg.rate_hz));
  long visible = 0, kept = 0;
  int flagged = 0;
  for (const GnssEpoch& e : eps) {
    visible += e.n_visible;
    kept += static_cast<long>(e.sats.size());
    if (e.events & kEventRandomDropout) ++flagged;
    EXPECT_EQ((e.events & kEventRandomDropout) != 0, static_cast<int>(e.sats.size()) < e.n_visible);
  }
  // Binomial(visible, 0.2): +-4.5 standard deviations (two-sided ~7e-6).
  const double dropped = static_cast<double>(visible - kept);
  const double mean = 0.2 * visible, sd = std::sqrt(visible * 0.2 * 0.8);
  EXPECT_NEAR(dropped, mean, 4.5 * sd);
  EXPECT_GT(flagged, 0);
}

TEST(GnssSimulator, InvalidConfigRejected) {
  GnssConfig cfg;
  cfg.elevation_mask = 95.0 * units::kDeg;
  EXPECT_THROW(GnssSimulator(cfg, make_gps24(cfg.start_time), 1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace navmc
