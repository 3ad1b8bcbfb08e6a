// Validation of `navmc characterize` (issue 8): static data generated from each built-in grade
// with navmc's own IMU model (ImuSimulator, 100 Hz, fixed seed) is characterised, and the
// generating parameters must be recovered within bounds set by the record length.
//
// Bounds (T = record length, tau_c = GM correlation time, K = number of clusters):
//  - white density: 4 x 1/sqrt(2 (K - 1)) with K = T / 1 s, the 1-sigma of the ADEV at tau = 1 s
//    (IEEE 952 C.2); the term fit uses many octaves, so this is conservative.
//  - GM sigma: 4 x 1.5 x sqrt(tau_c / (2 T)). sqrt(tau_c / 2T) is the relative 1-sigma of a
//    variance estimated from a GM record of length T (Var(s^2)/s^4 = (2/T) int R^2 / s^4 =
//    2 tau_c / T); 1.5 allows for the ACF fit's inefficiency (measured: rms error 1.1-1.2 x that
//    value over 48 simulated axis-records of the paper grade; the 8 seeds used for that were
//    not the ones below).
//  - GM tau: |ln(tau_hat / tau_c)| <= 4 x 2 x sqrt(2 tau_c / T): sqrt(2 tau_c/T) is the AR(1)
//    maximum-likelihood 1-sigma; the ACF fit was measured at 1.6-1.8 x that (same runs).
//  - A GM term must be found when its Allan hump stands clear of the white noise:
//    D = 0.6166 sigma sqrt(1.89 tau_c) / N >= 5 (the GM ADEV peak, 0.6166 sigma at 1.89 tau_c,
//    over the white ADEV there), and the bounds above apply; it must not be found when
//    D <= 0.1 (or sigma = 0). In between detection depends on the record and, if found, only
//    the order of magnitude is asserted (sigma within x2, tau within x4): the bounds above
//    neglect the white noise in the low-pass bins, which dominates there.
#include "navmc/imu/characterize.hpp"

#include "navmc/imu/characterize_report.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace navmc {
namespace {

constexpr double kRate = 100.0;
constexpr std::uint64_t kSeed = 8;
constexpr double kEarthRate = 7.292115e-5;  // rad/s

// Static truth at latitude 45 deg, body = NED: Earth rate (cos lat, 0, -sin lat) and specific
// force (0, 0, -g). Constant increments are what generate_stationary gives, without storing
// millions of states.
Characterization characterize_simulated(const ImuErrorModel& model, double hours) {
  const double dt = 1.0 / kRate;
  ImuSimulator sim(model, kSeed, 0);
  StaticCharacterizer ch(kRate);
  ImuIncrement truth;
  truth.dt = dt;
  const double c = std::cos(45.0 * units::kDeg);
  truth.dtheta_ib_b = Eigen::Vector3d(kEarthRate * c, 0.0, -kEarthRate * c) * dt;
  truth.dv_ib_b = Eigen::Vector3d(0.0, 0.0, -9.806) * dt;
  const auto n = static_cast<std::uint64_t>(hours * units::kHour * kRate);
  for (std::uint64_t k = 0; k < n; ++k) {
    truth.t = static_cast<double>(k + 1) * dt;
    const ImuIncrement z = sim.measure(truth);
    ch.add(z.dtheta_ib_b / dt, z.dv_ib_b / dt);
  }
  return ch.finish();
}

void check_grade(const std::string& grade, double hours) {
  const ImuErrorModel truth = imu_grade(grade);
  const Characterization c = characterize_simulated(truth, hours);
  const double T = hours * units::kHour;
  const double white_bound = 4.0 / std::sqrt(2.0 * (T / 1.0 - 1.0));
  for (std::size_t i = 0; i < 6; ++i) {
    const ChannelCharacterization& ch = c.channels[i];
    const InertialSensorErrors& e = i < 3 ? truth.gyro : truth.accel;
    const int a = static_cast<int>(i % 3);
    const double N = e.white_noise_density[a];
    const double sigma = e.gauss_markov_sigma[a];
    const double tau = e.gauss_markov_tau[a];
    SCOPED_TRACE(grade + " " + ch.name + ": " + ch.gm_decision);
    EXPECT_NEAR(ch.white / N, 1.0, white_bound) << "white " << ch.white << " true " << N;
    const double D = sigma > 0.0 ? 0.6166 * sigma * std::sqrt(1.89 * tau) / N : 0.0;
    if (D >= 5.0) {
      EXPECT_TRUE(ch.gm_detected) << "D = " << D;
    }
    if (D <= 0.1) {
      EXPECT_FALSE(ch.gm_detected) << "D = " << D;
    }
    if (ch.gm_detected && sigma > 0.0 && D >= 5.0) {
      EXPECT_NEAR(ch.gm_sigma / sigma, 1.0, 6.0 * std::sqrt(tau / (2.0 * T)))
          << "sigma " << ch.gm_sigma << " true " << sigma;
      EXPECT_LE(std::abs(std::log(ch.gm_tau / tau)), 8.0 * std::sqrt(2.0 * tau / T))
          << "tau " << ch.gm_tau << " true " << tau;
    } else if (ch.gm_detected && sigma > 0.0) {
      // Transition zone (white noise comparable to the GM hump): the record-length bounds do
      // not hold, only the order of magnitude is asserted.
      EXPECT_LE(std::abs(std::log(ch.gm_sigma / sigma)), std::log(2.0)) << "sigma " << ch.gm_sigma;
      EXPECT_LE(std::abs(std::log(ch.gm_tau / tau)), std::log(4.0)) << "tau " << ch.gm_tau;
    }
    // No bias random walk in any built-in grade: none may appear where nothing could mimic it
    // (no GM at all, or a GM that was identified).
    if (sigma == 0.0 || ch.gm_detected) {
      EXPECT_EQ(ch.rate_random_walk, 0.0) << "fitted K " << (ch.gm_detected ? ch.fit_with_gm : ch.fit_without_gm).rate_random_walk;
    }
    std::printf("[%s %s] white %.4g / %.4g (hf %.4g, line %.4g); GM %s sigma %.4g / %.4g tau %.4g / %.4g (D %.2g); K %.3g; LSB %.3g / %.3g\n",
                grade.c_str(), ch.name.c_str(), ch.white, N, ch.white_high_frequency, ch.slopes.white,
                ch.gm_detected ? "yes" : "no", ch.gm_sigma, sigma, ch.gm_tau, tau, D, ch.rate_random_walk,
                ch.quantization_lsb, e.quantization);
  }
}

TEST(CharacterizeBuiltinGrade, PaperMems8h) { check_grade("paper-mems", 8.0); }
TEST(CharacterizeBuiltinGrade, IndustrialMems4h) { check_grade("industrial-mems", 4.0); }
TEST(CharacterizeBuiltinGrade, Tactical2h) { check_grade("tactical", 2.0); }
TEST(CharacterizeBuiltinGrade, ConsumerMems2h) { check_grade("consumer-mems", 2.0); }
TEST(CharacterizeBuiltinGrade, Navigation12h) { check_grade("navigation", 12.0); }

TEST(CharacterizeBuiltinGrade, QuantizationRecoveredWhereItDominatesShortTau) {
  // Tactical gyro: LSB 2e-6 rad, whose ADEV sqrt(3) (LSB / sqrt(12)) / tau exceeds the white
  // part 2.9e-6 / sqrt(tau) up to tau ~ 0.25 s, so the -1 term is determined by the short
  // octaves (K > 1e5 clusters: statistical error < 1 %). The bound, 10 %, is the model error:
  // rounding with carry-over gives an error uniform over one LSB only approximately.
  // Tactical accel: LSB 1e-4 m/s is 8x below the white ADEV at 0.16 s (the shortest fitted
  // cluster), so it is not significant and must not be reported.
  const ImuErrorModel truth = imu_grade("tactical");
  const Characterization c = characterize_simulated(truth, 1.0);
  EXPECT_NEAR(c.model.gyro.quantization / truth.gyro.quantization, 1.0, 0.10);
  EXPECT_EQ(c.model.accel.quantization, 0.0);
  const Characterization p = characterize_simulated(imu_grade("paper-mems"), 1.0);
  EXPECT_EQ(p.model.gyro.quantization, 0.0);  // none generated: none invented
  EXPECT_EQ(p.model.accel.quantization, 0.0);
}

TEST(CharacterizeRandomWalk, DoesNotInventGaussMarkov) {
  // White noise + bias random walk only. A random walk's autocorrelation decays over ~T, so an
  // exponential fit finds tau of order T: it must be rejected, and the walk reported as K.
  // K bound: 4 x 1/sqrt(2 (K_c - 1)) with K_c = 16 clusters (tau = T/16, where the +1/2 slope
  // dominates), i.e. 73 %.
  ImuErrorModel m;
  m.gyro.white_noise_density.setConstant(0.1 * units::kDegPerSqrtHour);
  m.gyro.bias_random_walk.setConstant(2.0 * units::kDegPerHour / std::sqrt(units::kHour));
  m.accel.white_noise_density.setConstant(100.0 * units::kMicroGPerSqrtHz);
  m.accel.bias_random_walk.setConstant(2.0 * units::kMicroG);
  const Characterization c = characterize_simulated(m, 4.0);
  for (std::size_t i = 0; i < 6; ++i) {
    const ChannelCharacterization& ch = c.channels[i];
    const InertialSensorErrors& e = i < 3 ? m.gyro : m.accel;
    SCOPED_TRACE(ch.name + ": " + ch.gm_decision);
    EXPECT_FALSE(ch.gm_detected);
    EXPECT_TRUE(ch.rrw_significant);
    const double K = e.bias_random_walk[static_cast<int>(i % 3)];
    EXPECT_NEAR(ch.rate_random_walk / K, 1.0, 4.0 / std::sqrt(2.0 * 15.0)) << ch.rate_random_walk << " true " << K;
    std::printf("[rw %s] K %.4g / %.4g; ACF tau %.4g s; %s\n", ch.name.c_str(), ch.rate_random_walk, K,
                ch.acf.tau, ch.gm_decision.c_str());
  }
  EXPECT_EQ(c.model.gyro.gauss_markov_sigma, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.model.accel.gauss_markov_sigma, Eigen::Vector3d::Zero());
}

TEST(CharacterizeGradeFile, LoadsBackThroughTheGradeParser) {
  const ImuErrorModel truth = imu_grade("industrial-mems");
  const Characterization c = characterize_simulated(truth, 1.0);
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "navmc_h8_grade.toml";
  std::ofstream(p) << characterization_grade_text(c, "my-unit", "simulated.csv");
  const ImuErrorModel back = load_imu_grade_file(p.string());
  for (int a = 0; a < 3; ++a) {
    // format_imu_grade writes 15 significant digits.
    EXPECT_NEAR(back.gyro.white_noise_density[a], c.model.gyro.white_noise_density[a], 1e-13 * c.model.gyro.white_noise_density[a]);
    EXPECT_NEAR(back.accel.white_noise_density[a], c.model.accel.white_noise_density[a], 1e-13 * c.model.accel.white_noise_density[a]);
    EXPECT_NEAR(back.gyro.gauss_markov_sigma[a], c.model.gyro.gauss_markov_sigma[a], 1e-13 * truth.gyro.gauss_markov_sigma[a]);
    EXPECT_NEAR(back.gyro.gauss_markov_tau[a], c.model.gyro.gauss_markov_tau[a], 1e-12 * c.model.gyro.gauss_markov_tau[a]);
    EXPECT_NEAR(back.gyro.bias_random_walk[a], c.model.gyro.bias_random_walk[a], 1e-13 * truth.gyro.white_noise_density[a]);
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "navmc_h8_report";
  write_characterization_data(c, dir.string());
  EXPECT_TRUE(std::filesystem::exists(dir / "allan.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "acf.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  const std::string md = format_characterization_report(c, nullptr, "simulated.csv", p.string(), "test");
  EXPECT_NE(md.find("## Gyros"), std::string::npos);
  EXPECT_NE(md.find("Figures not made: test"), std::string::npos);
}

}  // namespace
}  // namespace navmc
