#include "navmc/imu/imu_simulator.hpp"

#include "navmc/imu/allan_deviation.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/units.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace navmc {
namespace {

constexpr std::uint64_t kSeed = 0x5eed'1234'abcdULL;

/// Stationary IMU: zero true increments at a fixed rate.
std::vector<ImuIncrement> static_truth(std::size_t n, double dt) {
  std::vector<ImuIncrement> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    v[k].dt = dt;
    v[k].t = static_cast<double>(k + 1) * dt;
  }
  return v;
}

/// Pseudo-random true increments for deterministic checks (drawn from a stream the simulator
/// never uses, so inputs and IMU errors are unrelated).
std::vector<ImuIncrement> moving_truth(std::size_t n, double dt) {
  const PhiloxStream s(99, 0, NoiseSource::kTrajectory);
  std::vector<ImuIncrement> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    v[k].dt = dt;
    v[k].t = static_cast<double>(k + 1) * dt;
    for (int i = 0; i < 3; ++i) {
      v[k].dv_ib_b[i] = (i == 2 ? -9.8 * dt : 0.0) + 0.05 * s.normal(6 * k + i);
      v[k].dtheta_ib_b[i] = 0.01 * s.normal(6 * k + 3 + i);
    }
  }
  return v;
}

/// Two-sided chi-square acceptance interval for (sum of n squared N(0, sigma^2)) / (n sigma^2).
std::pair<double, double> chi2_ratio_bounds(double n, double alpha) {
  const boost::math::chi_squared chi2(n);
  return {boost::math::quantile(chi2, alpha / 2) / n,
          boost::math::quantile(boost::math::complement(chi2, alpha / 2)) / n};
}

/// Everything on: the union of the paper's stochastic terms and the tactical grade's
/// deterministic/per-run terms plus random walks, fixed errors and quantization.
ImuErrorModel everything_model() {
  ImuErrorModel m = imu_grade("tactical");
  const ImuErrorModel p = imu_grade("paper-mems");
  m.accel.white_noise_density = p.accel.white_noise_density;
  m.gyro.white_noise_density = p.gyro.white_noise_density;
  m.accel.gauss_markov_sigma = p.accel.gauss_markov_sigma;
  m.accel.gauss_markov_tau = p.accel.gauss_markov_tau;
  m.gyro.gauss_markov_sigma = p.gyro.gauss_markov_sigma;
  m.gyro.gauss_markov_tau = p.gyro.gauss_markov_tau;
  m.accel.bias_random_walk = Eigen::Vector3d::Constant(1e-4);
  m.gyro.bias_random_walk = Eigen::Vector3d::Constant(1e-6);
  m.accel.fixed_bias = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  m.gyro.fixed_bias = Eigen::Vector3d(1e-5, 2e-5, -3e-5);
  m.gyro_g_sensitivity = Eigen::Matrix3d::Constant(1e-6);
  return m;
}

// ---------------------------------------------------------------------------------------------
// White noise: Allan deviation at tau = 1 s equals the grade's density (ADEV = q / sqrt(tau)).
// N = 360 000 samples (1 h at 100 Hz), cluster m = 100. For white rate noise the overlapping
// estimator has edf = (3 (N-1) / (2m) - 2 (N-2) / N) * 4m^2 / (4m^2 + 5) ~ 5396 (Riley, NIST SP
// 1065, Table 12), so sigma_hat/sigma has relative std 1/sqrt(2 edf) ~ 0.96 %; the cruder
// 1/sqrt(2 (N/m - 1)) gives 1.18 %. The 5 % bound is > 4 sigma even by the cruder figure, and
// the test also checks that the chi-square(edf) interval at alpha = 1e-5 lies inside it.
TEST(ImuSimulator, WhiteNoiseAllanDeviationAtOneSecond) {
  ImuErrorModel model;
  const ImuErrorModel paper = imu_grade("paper-mems");
  model.accel.white_noise_density = paper.accel.white_noise_density;
  model.gyro.white_noise_density = paper.gyro.white_noise_density;
  const double dt = 0.01;
  const std::size_t n = 360000;
  const std::size_t m = 100;
  const ImuSimulation sim = simulate_imu(model, static_truth(n, dt), kSeed, 7);

  const double nn = static_cast<double>(n + 1);  // phase points
  const double md = static_cast<double>(m);
  const double edf = (3.0 * (nn - 1.0) / (2.0 * md) - 2.0 * (nn - 2.0) / nn) * 4.0 * md * md /
                     (4.0 * md * md + 5.0);
  const auto [lo2, hi2] = chi2_ratio_bounds(edf, 1e-5);
  ASSERT_GT(std::sqrt(lo2), 0.95);
  ASSERT_LT(std::sqrt(hi2), 1.05);

  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> dv(n), dth(n);
    for (std::size_t k = 0; k < n; ++k) {
      dv[k] = sim.measured[k].dv_ib_b[axis];
      dth[k] = sim.measured[k].dtheta_ib_b[axis];
    }
    const double adev_a = overlapping_allan_deviation(dv, dt, m);
    const double adev_g = overlapping_allan_deviation(dth, dt, m);
    const double ratio_a = adev_a / model.accel.white_noise_density[axis];
    const double ratio_g = adev_g / model.gyro.white_noise_density[axis];
    EXPECT_NEAR(ratio_a, 1.0, 0.05) << "accel axis " << axis;
    EXPECT_NEAR(ratio_g, 1.0, 0.05) << "gyro axis " << axis;
    RecordProperty("adev_ratio_accel_" + std::to_string(axis), std::to_string(ratio_a));
    RecordProperty("adev_ratio_gyro_" + std::to_string(axis), std::to_string(ratio_g));
    std::printf("ADEV(1 s)/q axis %d: accel %.4f gyro %.4f\n", axis, ratio_a, ratio_g);
  }
}

// ---------------------------------------------------------------------------------------------
// Gauss-Markov bias: stationary sigma and autocorrelation exp(-1) at lag tau.
// R = 4000 independent runs x 3 axes = 12 000 independent values per sensor at each time (the
// initial value is drawn from the stationary law, so each time slice is iid N(0, sigma^2)).
// Sigma: n s^2 / sigma^2 ~ chi-square(n), two-sided alpha = 1e-4 -> s^2/sigma^2 in [0.951, 1.051].
// Autocorrelation: the sample correlation of n iid bivariate-normal pairs has std
// (1 - rho^2)/sqrt(n) = 0.0079 for rho = e^-1, n = 12 000; 10 % of e^-1 = 0.037 is 4.7 std.
// The IMU rate alternates 0.25 s / 0.75 s to exercise the exact discretization at a varying dt.
TEST(ImuSimulator, GaussMarkovSigmaAndAutocorrelation) {
  const ImuErrorModel paper = imu_grade("paper-mems");
  ImuErrorModel model;
  model.accel.gauss_markov_sigma = paper.accel.gauss_markov_sigma;
  model.accel.gauss_markov_tau = paper.accel.gauss_markov_tau;
  model.gyro.gauss_markov_sigma = paper.gyro.gauss_markov_sigma;
  model.gyro.gauss_markov_tau = paper.gyro.gauss_markov_tau;
  const double tau = 270.0;
  ASSERT_EQ(model.accel.gauss_markov_tau[0], tau);
  ASSERT_EQ(model.gyro.gauss_markov_tau[0], tau);

  std::vector<ImuIncrement> truth(541);
  double t = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    truth[k].dt = (k % 2 == 0) ? 0.25 : 0.75;
    t += truth[k].dt;
    truth[k].t = t;
  }
  // Bias of interval 540 is the initial value propagated over intervals 0..539 = 270 s.
  double elapsed = 0.0;
  for (std::size_t k = 0; k < 540; ++k) elapsed += truth[k].dt;
  ASSERT_DOUBLE_EQ(elapsed, tau);

  const int runs = 4000;
  double s00_a = 0, s11_a = 0, s01_a = 0, s00_g = 0, s11_g = 0, s01_g = 0;
  for (int r = 0; r < runs; ++r) {
    ImuSimulator sim(model, kSeed, static_cast<std::uint32_t>(r));
    Eigen::Vector3d a0 = Eigen::Vector3d::Zero();
    Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < truth.size(); ++k) {
      sim.measure(truth[k]);
      if (k == 0) {
        a0 = sim.accel_bias().cwiseQuotient(model.accel.gauss_markov_sigma);
        g0 = sim.gyro_bias().cwiseQuotient(model.gyro.gauss_markov_sigma);
      }
    }
    const Eigen::Vector3d a1 = sim.accel_bias().cwiseQuotient(model.accel.gauss_markov_sigma);
    const Eigen::Vector3d g1 = sim.gyro_bias().cwiseQuotient(model.gyro.gauss_markov_sigma);
    s00_a += a0.squaredNorm();
    s11_a += a1.squaredNorm();
    s01_a += a0.dot(a1);
    s00_g += g0.squaredNorm();
    s11_g += g1.squaredNorm();
    s01_g += g0.dot(g1);
  }
  const double n = 3.0 * runs;
  const auto [lo, hi] = chi2_ratio_bounds(n, 1e-4);
  for (double v : {s00_a / n, s11_a / n, s00_g / n, s11_g / n}) {
    EXPECT_GT(v, lo);
    EXPECT_LT(v, hi);
  }
  const double rho_a = s01_a / std::sqrt(s00_a * s11_a);
  const double rho_g = s01_g / std::sqrt(s00_g * s11_g);
  const double e1 = std::exp(-1.0);
  EXPECT_NEAR(rho_a, e1, 0.1 * e1);
  EXPECT_NEAR(rho_g, e1, 0.1 * e1);
  std::printf("GM var ratio accel %.4f %.4f gyro %.4f %.4f (chi2 bounds %.4f..%.4f); "
              "rho(tau) accel %.4f gyro %.4f (e^-1 = %.4f)\n",
              s00_a / n, s11_a / n, s00_g / n, s11_g / n, lo, hi, rho_a, rho_g, e1);
}

// Bias random walk: after T seconds the variance is q^2 T (bias of interval k has k steps).
// R = 4000 runs x 3 axes; chi-square(12 000) bounds at alpha = 1e-4.
TEST(ImuSimulator, BiasRandomWalkVarianceGrowsLinearly) {
  ImuErrorModel model;
  model.accel.bias_random_walk = Eigen::Vector3d::Constant(2e-4);
  model.gyro.bias_random_walk = Eigen::Vector3d::Constant(3e-6);
  const std::vector<ImuIncrement> truth = static_truth(101, 1.0);
  const int runs = 4000;
  double sa = 0, sg = 0;
  for (int r = 0; r < runs; ++r) {
    ImuSimulator sim(model, kSeed, static_cast<std::uint32_t>(r));
    for (const ImuIncrement& inc : truth) sim.measure(inc);
    sa += sim.accel_bias().squaredNorm();
    sg += sim.gyro_bias().squaredNorm();
  }
  const double n = 3.0 * runs;
  const double T = 100.0;
  const auto [lo, hi] = chi2_ratio_bounds(n, 1e-4);
  const double ra = sa / n / (4e-8 * T);
  const double rg = sg / n / (9e-12 * T);
  EXPECT_GT(ra, lo);
  EXPECT_LT(ra, hi);
  EXPECT_GT(rg, lo);
  EXPECT_LT(rg, hi);
  std::printf("RW var ratio accel %.4f gyro %.4f (bounds %.4f..%.4f)\n", ra, rg, lo, hi);
}

// Turn-on bias: constant within a run, N(fixed, sigma^2) across runs. Chi-square(3 R) as above,
// on the deviations from the fixed bias.
TEST(ImuSimulator, TurnOnBiasSpreadAcrossRuns) {
  ImuErrorModel model;
  model.accel.turn_on_bias_sigma = Eigen::Vector3d(1e-2, 2e-2, 3e-2);
  model.accel.fixed_bias = Eigen::Vector3d::Constant(0.5);
  model.gyro.turn_on_bias_sigma = Eigen::Vector3d::Constant(1e-4);
  const int runs = 4000;
  double sa = 0, sg = 0;
  for (int r = 0; r < runs; ++r) {
    const ImuRunErrors e = draw_imu_run_errors(model, kSeed, static_cast<std::uint32_t>(r));
    sa += (e.accel_bias_constant - model.accel.fixed_bias)
              .cwiseQuotient(model.accel.turn_on_bias_sigma)
              .squaredNorm();
    sg += e.gyro_bias_constant.cwiseQuotient(model.gyro.turn_on_bias_sigma).squaredNorm();
  }
  const double n = 3.0 * runs;
  const auto [lo, hi] = chi2_ratio_bounds(n, 1e-4);
  EXPECT_GT(sa / n, lo);
  EXPECT_LT(sa / n, hi);
  EXPECT_GT(sg / n, lo);
  EXPECT_LT(sg / n, hi);

  // Constant within a run.
  ImuSimulator sim(model, kSeed, 3);
  const Eigen::Vector3d b0 = sim.accel_bias();
  for (const ImuIncrement& inc : static_truth(500, 0.01)) sim.measure(inc);
  EXPECT_EQ(sim.accel_bias(), b0);
}

// ---------------------------------------------------------------------------------------------
// Quantization with residual carry-over.
TEST(ImuSimulator, QuantizationCarryOverTracksTruth) {
  ImuErrorModel model;
  model.accel.quantization = 1e-4;  // m/s per LSB (tactical)
  model.gyro.quantization = 2e-6;   // rad per LSB
  const std::vector<ImuIncrement> truth = moving_truth(20000, 0.01);
  const ImuSimulation sim = simulate_imu(model, truth, kSeed, 0);
  Eigen::Vector3d sum_true_v = Eigen::Vector3d::Zero(), sum_meas_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_true_t = Eigen::Vector3d::Zero(), sum_meas_t = Eigen::Vector3d::Zero();
  double worst_v = 0.0, worst_t = 0.0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const ImuIncrement& q = sim.measured[k];
    for (int i = 0; i < 3; ++i) {
      // Every output is an exact integer multiple of the LSB.
      ASSERT_EQ(q.dv_ib_b[i], 1e-4 * std::nearbyint(q.dv_ib_b[i] / 1e-4)) << k;
      ASSERT_EQ(q.dtheta_ib_b[i], 2e-6 * std::nearbyint(q.dtheta_ib_b[i] / 2e-6)) << k;
    }
    sum_true_v += truth[k].dv_ib_b;
    sum_meas_v += q.dv_ib_b;
    sum_true_t += truth[k].dtheta_ib_b;
    sum_meas_t += q.dtheta_ib_b;
    worst_v = std::max(worst_v, (sum_meas_v - sum_true_v).cwiseAbs().maxCoeff());
    worst_t = std::max(worst_t, (sum_meas_t - sum_true_t).cwiseAbs().maxCoeff());
  }
  // The carried residual is |r| <= LSB/2; the running double sums (|sum| ~ 2000 m/s) add at
  // most ~1e-11, so half an LSB plus 1 % is a tight and safe bound (the brief asks <= 1 LSB).
  EXPECT_LE(worst_v, 0.51e-4);
  EXPECT_LE(worst_t, 0.51 * 2e-6);
  // Without carry-over the error would random-walk to ~LSB * sqrt(N/12) ~ 40 LSB: the check is
  // sensitive. Also the quantizer must actually change the data.
  EXPECT_GT((sim.measured[5].dv_ib_b - truth[5].dv_ib_b).cwiseAbs().maxCoeff(), 0.0);
  std::printf("quantization worst cumulative error: %.3f LSB (accel), %.3f LSB (gyro)\n",
              worst_v / 1e-4, worst_t / 2e-6);
}

// ---------------------------------------------------------------------------------------------
// Deterministic terms with every stochastic term off: exact model equations.
TEST(ImuSimulator, DeterministicTermsActAsSpecified) {
  ImuErrorModel model;
  model.accel.scale_factor = Eigen::Vector3d(100e-6, -200e-6, 300e-6);
  model.accel.misalignment << 0, 1e-4, -2e-4, 3e-4, 0, 4e-4, -5e-4, 6e-4, 0;
  model.accel.fixed_bias = Eigen::Vector3d(1e-2, -2e-2, 3e-2);
  model.gyro.scale_factor = Eigen::Vector3d(-50e-6, 60e-6, 70e-6);
  model.gyro.misalignment << 0, -1e-4, 2e-4, 1.5e-4, 0, -3e-4, 2.5e-4, 1e-5, 0;
  model.gyro.fixed_bias = Eigen::Vector3d(1e-5, 2e-5, -3e-5);
  model.gyro_g_sensitivity << 1e-5, -2e-5, 3e-5, 4e-5, 5e-5, -6e-5, 7e-5, 8e-5, 9e-5;

  Eigen::Matrix3d A_a = Eigen::Matrix3d::Identity() + model.accel.misalignment;
  A_a.diagonal() += model.accel.scale_factor;
  Eigen::Matrix3d A_g = Eigen::Matrix3d::Identity() + model.gyro.misalignment;
  A_g.diagonal() += model.gyro.scale_factor;

  const std::vector<ImuIncrement> truth = moving_truth(1000, 0.005);
  const ImuSimulation a = simulate_imu(model, truth, kSeed, 0);
  const ImuSimulation b = simulate_imu(model, truth, kSeed + 1, 17);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const ImuIncrement& x = truth[k];
    const Eigen::Vector3d dv = A_a * x.dv_ib_b + model.accel.fixed_bias * x.dt;
    const Eigen::Vector3d dth =
        A_g * x.dtheta_ib_b + model.gyro_g_sensitivity * x.dv_ib_b + model.gyro.fixed_bias * x.dt;
    // Values are <= 0.5 m/s and 0.05 rad; 1e-15 allows a few roundings of the 3x3 product.
    EXPECT_LT((a.measured[k].dv_ib_b - dv).cwiseAbs().maxCoeff(), 1e-15) << k;
    EXPECT_LT((a.measured[k].dtheta_ib_b - dth).cwiseAbs().maxCoeff(), 1e-15) << k;
    EXPECT_EQ(a.measured[k].t, x.t);
    EXPECT_EQ(a.measured[k].dt, x.dt);
    EXPECT_EQ(a.accel_bias[k], model.accel.fixed_bias);
    EXPECT_EQ(a.gyro_bias[k], model.gyro.fixed_bias);
    // Nothing is random: other seeds and runs give the same output.
    EXPECT_EQ(a.measured[k].dv_ib_b, b.measured[k].dv_ib_b);
    EXPECT_EQ(a.measured[k].dtheta_ib_b, b.measured[k].dtheta_ib_b);
  }
}

// The documented stream contract: white noise of sample k, axis i is normal(3k + i) of
// kImuAccelWhite / kImuGyroWhite, scaled by density * sqrt(dt); checked across the simulator's
// internal batch boundaries. Turn-on, scale-factor, misalignment and g-sensitivity draws use
// the documented sources and indices.
TEST(ImuSimulator, StreamContract) {
  ImuErrorModel model;
  model.accel.white_noise_density = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  model.gyro.white_noise_density = Eigen::Vector3d::Constant(1e-4);
  const double dt = 0.01;
  const std::uint32_t run = 42;
  const ImuSimulation sim = simulate_imu(model, static_truth(1100, dt), kSeed, run);
  const PhiloxStream wa(kSeed, run, NoiseSource::kImuAccelWhite);
  const PhiloxStream wg(kSeed, run, NoiseSource::kImuGyroWhite);
  for (std::size_t k : {0u, 1u, 254u, 255u, 256u, 257u, 511u, 512u, 1099u}) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(sim.measured[k].dv_ib_b[i],
                       model.accel.white_noise_density[i] * std::sqrt(dt) * wa.normal(3 * k + i));
      EXPECT_DOUBLE_EQ(sim.measured[k].dtheta_ib_b[i],
                       model.gyro.white_noise_density[i] * std::sqrt(dt) * wg.normal(3 * k + i));
    }
  }

  ImuErrorModel per_run;
  per_run.accel.turn_on_bias_sigma = Eigen::Vector3d::Constant(1e-2);
  per_run.gyro.turn_on_bias_sigma = Eigen::Vector3d::Constant(1e-4);
  per_run.accel.scale_factor_sigma = Eigen::Vector3d::Constant(1e-3);
  per_run.gyro.misalignment_sigma = 1e-3;
  per_run.gyro_g_sensitivity_sigma = 1e-5;
  const ImuRunErrors e = draw_imu_run_errors(per_run, kSeed, run);
  const PhiloxStream ta(kSeed, run, NoiseSource::kImuAccelTurnOn);
  const PhiloxStream tg(kSeed, run, NoiseSource::kImuGyroTurnOn);
  const PhiloxStream sa(kSeed, run, NoiseSource::kImuScaleMisalign, 0);
  const PhiloxStream sg(kSeed, run, NoiseSource::kImuScaleMisalign, 1);
  const PhiloxStream gs(kSeed, run, NoiseSource::kImuGSensitivity);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(e.accel_bias_constant[i], 1e-2 * ta.normal(i));
    EXPECT_DOUBLE_EQ(e.gyro_bias_constant[i], 1e-4 * tg.normal(i));
    EXPECT_DOUBLE_EQ(e.accel_matrix(i, i), 1.0 + 1e-3 * sa.normal(i));
    EXPECT_EQ(e.gyro_matrix(i, i), 1.0);
  }
  const int rows[6] = {0, 0, 1, 1, 2, 2};
  const int cols[6] = {1, 2, 0, 2, 0, 1};
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(e.gyro_matrix(rows[j], cols[j]), 1e-3 * sg.normal(3 + j));
    EXPECT_EQ(e.accel_matrix(rows[j], cols[j]), 0.0);
  }
  for (int j = 0; j < 9; ++j) {
    EXPECT_DOUBLE_EQ(e.gyro_g_sensitivity(j / 3, j % 3), 1e-5 * gs.normal(j));
  }
}

// The statistical GM test above cannot tell the exact discretization from the Euler one at
// dt << tau (they differ by O(dt/tau)); this pins the exact formula, including at dt = tau and
// dt = 10 tau where Euler would be grossly wrong, and the random-walk step q sqrt(dt) w.
TEST(ImuSimulator, BiasPropagationUsesExactDiscretization) {
  ImuErrorModel model;
  model.accel.gauss_markov_sigma = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  model.accel.gauss_markov_tau = Eigen::Vector3d(10.0, 20.0, 30.0);
  model.gyro.bias_random_walk = Eigen::Vector3d::Constant(1e-6);
  const std::uint32_t run = 3;
  const PhiloxStream init(kSeed, run, NoiseSource::kImuAccelMarkov, 1);
  const PhiloxStream drive(kSeed, run, NoiseSource::kImuAccelMarkov, 0);
  const PhiloxStream walk(kSeed, run, NoiseSource::kImuGyroRandomWalk, 0);
  ImuSimulator sim(model, kSeed, run);
  Eigen::Vector3d x, w = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) x[i] = model.accel.gauss_markov_sigma[i] * init.normal(i);
  EXPECT_EQ(sim.accel_bias(), x);  // stationary initial draw, before the first sample
  const double dts[] = {10.0, 300.0, 0.01, 0.01, 25.0};
  for (std::uint64_t k = 0; k < 5; ++k) {
    ImuIncrement inc;
    inc.dt = dts[k];
    sim.measure(inc);
    for (int i = 0; i < 3; ++i) {
      // 1e-12 relative: 1 - exp(-2 dt/tau) here vs -expm1 in the simulator differ by ~1e-13.
      EXPECT_NEAR(sim.accel_bias()[i], x[i], 1e-12 * model.accel.gauss_markov_sigma[i]) << k;
      EXPECT_NEAR(sim.gyro_bias()[i], w[i], 1e-18) << k;
      const double tau = model.accel.gauss_markov_tau[i];
      x[i] = std::exp(-dts[k] / tau) * x[i] + model.accel.gauss_markov_sigma[i] *
                                                 std::sqrt(1.0 - std::exp(-2.0 * dts[k] / tau)) *
                                                 drive.normal(3 * k + i);
      w[i] += 1e-6 * std::sqrt(dts[k]) * walk.normal(3 * k + i);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism and run independence with every term switched on.
bool bitwise_equal(const ImuSimulation& a, const ImuSimulation& b) {
  if (a.measured.size() != b.measured.size()) return false;
  for (std::size_t k = 0; k < a.measured.size(); ++k) {
    const ImuIncrement& x = a.measured[k];
    const ImuIncrement& y = b.measured[k];
    if (std::memcmp(x.dv_ib_b.data(), y.dv_ib_b.data(), 3 * sizeof(double)) != 0) return false;
    if (std::memcmp(x.dtheta_ib_b.data(), y.dtheta_ib_b.data(), 3 * sizeof(double)) != 0) {
      return false;
    }
    if (std::memcmp(a.accel_bias[k].data(), b.accel_bias[k].data(), 3 * sizeof(double)) != 0 ||
        std::memcmp(a.gyro_bias[k].data(), b.gyro_bias[k].data(), 3 * sizeof(double)) != 0) {
      return false;
    }
  }
  return true;
}

TEST(ImuSimulator, SameSeedAndRunIsBitwiseIdentical) {
  const ImuErrorModel model = everything_model();
  ASSERT_FALSE(model.validate().has_value());
  const std::vector<ImuIncrement> truth = moving_truth(3000, 0.01);
  const ImuSimulation a = simulate_imu(model, truth, kSeed, 5);
  const ImuSimulation b = simulate_imu(model, truth, kSeed, 5);
  EXPECT_TRUE(bitwise_equal(a, b));
  const ImuSimulation c = simulate_imu(model, truth, kSeed, 6);
  const ImuSimulation d = simulate_imu(model, truth, kSeed + 1, 5);
  EXPECT_FALSE(bitwise_equal(a, c));
  EXPECT_FALSE(bitwise_equal(a, d));
  // Different runs differ in every stochastic part, not just somewhere.
  EXPECT_NE(a.run_errors.accel_bias_constant, c.run_errors.accel_bias_constant);
  EXPECT_NE(a.accel_bias[2999], c.accel_bias[2999]);
  EXPECT_NE(a.measured[0].dv_ib_b, c.measured[0].dv_ib_b);
}

TEST(ImuSimulator, ResultsIndependentOfRunOrder) {
  const ImuErrorModel model = everything_model();
  const std::vector<ImuIncrement> truth = moving_truth(700, 0.01);
  std::vector<ImuSimulation> forward, backward(4);
  for (std::uint32_t r = 0; r < 4; ++r) forward.push_back(simulate_imu(model, truth, kSeed, r));
  for (std::uint32_t r = 4; r-- > 0;) backward[r] = simulate_imu(model, truth, kSeed, r);
  // Interleaved: four streaming simulators stepped round-robin, as threads might.
  std::vector<ImuSimulator> sims;
  std::vector<ImuSimulation> interleaved(4);
  for (std::uint32_t r = 0; r < 4; ++r) sims.emplace_back(model, kSeed, r);
  for (const ImuIncrement& inc : truth) {
    for (std::uint32_t r = 0; r < 4; ++r) {
      interleaved[r].measured.push_back(sims[r].measure(inc));
      interleaved[r].accel_bias.push_back(sims[r].accel_bias());
      interleaved[r].gyro_bias.push_back(sims[r].gyro_bias());
    }
  }
  for (std::uint32_t r = 0; r < 4; ++r) {
    EXPECT_TRUE(bitwise_equal(forward[r], backward[r])) << r;
    EXPECT_TRUE(bitwise_equal(forward[r], interleaved[r])) << r;
  }
}

TEST(ImuSimulator, RejectsInvalidModelAndInterval) {
  ImuErrorModel bad;
  bad.gyro.gauss_markov_tau[1] = 0.0;
  EXPECT_THROW(ImuSimulator(bad, kSeed, 0), std::invalid_argument);
  ImuSimulator sim(ImuErrorModel{}, kSeed, 0);
  ImuIncrement inc;
  inc.dt = 0.0;
  EXPECT_THROW(sim.measure(inc), std::invalid_argument);
}

}  // namespace
}  // namespace navmc
