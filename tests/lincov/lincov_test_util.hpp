#pragma once
// Shared by the LinCov tests: a seeded in-memory Monte Carlo ensemble and the chi-square band
// comparison of its NED RMS against a predicted RMS (LinCov's, or the filter's own sigma).
#include "navmc/lincov/lincov.hpp"
#include "navmc/lincov/sampling_band.hpp"
#include "navmc/run/scenario.hpp"
#include "navmc/run/single_run.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace navmc::lincov::testing {

// Per record epoch the ensemble mean square of the 9 NED components.
struct EnsembleRms {
  std::vector<double> t;
  std::vector<Eigen::Matrix<double, 9, 1>> rms;
  int runs = 0;
};

inline EnsembleRms ensemble_rms(const PreparedScenario& prep, int runs) {
  std::vector<RunResult> res(static_cast<std::size_t>(runs));
  tbb::parallel_for(0, runs, [&](int i) {
    RunResult r = run_single(prep, static_cast<std::uint32_t>(i));
    for (EpochRecord& e : r.records) e.innovations.clear();
    res[static_cast<std::size_t>(i)] = std::move(r);
  });
  EnsembleRms out;
  out.runs = runs;
  const std::size_t K = res[0].records.size();
  for (const RunResult& r : res) {
    if (r.status != RunStatus::kOk || r.records.size() != K) return out;  // empty: no verdict
  }
  for (std::size_t k = 0; k < K; ++k) {
    Eigen::Matrix<double, 9, 1> ss = Eigen::Matrix<double, 9, 1>::Zero();
    for (const RunResult& r : res) {
      const EpochRecord& e = r.records[k];
      Eigen::Matrix<double, 9, 1> v;
      v << e.pos_error_ned, e.vel_error_ned, e.att_error_rpy_deg;
      ss += v.cwiseAbs2();
    }
    out.t.push_back(res[0].records[k].t);
    out.rms.push_back((ss / runs).cwiseSqrt());
  }
  return out;
}

// Per record epoch the ensemble mean and sample standard deviation (N - 1) of the 9 NED components.
struct EnsembleMoments {
  std::vector<double> t;
  std::vector<Eigen::Matrix<double, 9, 1>> mean, sd;
  int runs = 0;
};

inline EnsembleMoments ensemble_moments(const PreparedScenario& prep, int runs) {
  std::vector<RunResult> res(static_cast<std::size_t>(runs));
  tbb::parallel_for(0, runs, [&](int i) {
    RunResult r = run_single(prep, static_cast<std::uint32_t>(i));
    for (EpochRecord& e : r.records) e.innovations.clear();
    res[static_cast<std::size_t>(i)] = std::move(r);
  });
  EnsembleMoments out;
  out.runs = runs;
  const std::size_t K = res[0].records.size();
  for (const RunResult& r : res)
    if (r.status != RunStatus::kOk || r.records.size() != K) return out;  // empty: no verdict
  for (std::size_t k = 0; k < K; ++k) {
    Eigen::Matrix<double, 9, 1> s1 = Eigen::Matrix<double, 9, 1>::Zero(), s2 = s1;
    for (const RunResult& r : res) {
      const EpochRecord& e = r.records[k];
      Eigen::Matrix<double, 9, 1> v;
      v << e.pos_error_ned, e.vel_error_ned, e.att_error_rpy_deg;
      s1 += v;
    }
    const Eigen::Matrix<double, 9, 1> mean = s1 / runs;
    for (const RunResult& r : res) {
      const EpochRecord& e = r.records[k];
      Eigen::Matrix<double, 9, 1> v;
      v << e.pos_error_ned, e.vel_error_ned, e.att_error_rpy_deg;
      s2 += (v - mean).cwiseAbs2();
    }
    out.t.push_back(res[0].records[k].t);
    out.mean.push_back(mean);
    out.sd.push_back((s2 / (runs - 1)).cwiseSqrt());
  }
  return out;
}

// LinCov's NED mean and standard deviation (sqrt(moment - mean^2)) per record.
struct PredictedMoments {
  std::vector<Eigen::Matrix<double, 9, 1>> mean, sd;
};
inline PredictedMoments predicted_moments(const LinCovResult& lc, const NominalPass& nom) {
  PredictedMoments p;
  for (const LinCovRecord& r : lc.records) {
    const NedMoments m = ned_moments(r, nom.epochs[r.epoch].truth);
    p.mean.push_back(m.mean);
    p.sd.push_back((m.error.diagonal() - m.mean.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt());
  }
  return p;
}

// Gaussian errors with LinCov's mean mu and sd sigma: the ensemble mean gives
// t = (mean - mu) / (s / sqrt N) ~ t(N - 1) and the sample variance (N - 1) s^2 / sigma^2 ~
// chi-square(N - 1); both tested two-sided per (epoch from t_min, component), each family at
// level alpha with Bonferroni over its tests. RMS^2 = mean^2 + variance follows from the two.
// A component LinCov predicts deterministic (sd <= 1e-6 |mean|: a fixed error before anything has
// mixed noise into it, e.g. the attitude at t = 0) has no sampling band: there the ensemble must
// equal LinCov's mean to 1e-6 relative (attitude: plus the second-order term of the Euler map)
// and have sd <= 1e-6 |mean| (counted in `exact`).
struct MomentCheck {
  int tests = 0;  // per family
  int exact = 0, exact_outside = 0;
  int mean_outside = 0, sd_outside = 0;
  double t_crit = 0.0, sd_lo = 0.0, sd_hi = 0.0;  // |t| bound; band of s / sigma
  double worst_t = 0.0, worst_sd_lo = 1e300, worst_sd_hi = 0.0;
};

inline MomentCheck moment_check(const EnsembleMoments& mc, const PredictedMoments& p, double alpha,
                                double t_min = 0.0) {
  MomentCheck b;
  std::vector<std::size_t> epochs;
  for (std::size_t k = 0; k < mc.t.size(); ++k)
    if (mc.t[k] >= t_min) epochs.push_back(k);
  b.tests = static_cast<int>(epochs.size()) * 9;
  if (b.tests == 0 || p.mean.size() != mc.t.size() || mc.runs < 2) return b;
  const double a = alpha / b.tests;
  const double dof = mc.runs - 1.0;
  b.t_crit = boost::math::quantile(boost::math::complement(boost::math::students_t(dof), a / 2.0));
  const boost::math::chi_squared chi2(dof);
  b.sd_lo = std::sqrt(boost::math::quantile(chi2, a / 2.0) / dof);
  b.sd_hi = std::sqrt(boost::math::quantile(boost::math::complement(chi2, a / 2.0)) / dof);
  for (std::size_t k : epochs)
    for (int c = 0; c < 9; ++c) {
      const double mu = std::abs(p.mean[k](c));
      if (p.sd[k](c) <= 1e-6 * mu) {
        ++b.exact;
        // Position and velocity are linear maps of eps; roll/pitch/yaw are Euler differences, which
        // ned_map() linearises: allow their second-order term, |a|^2 in rad times deg.
        const double a = p.mean[k].tail<3>().norm();
        const double tol = c < 6 ? 1e-6 * mu : 1e-6 * mu + a * a * (std::acos(-1.0) / 180.0);
        if (!(std::abs(mc.mean[k](c) - p.mean[k](c)) <= tol && mc.sd[k](c) <= 1e-6 * mu)) ++b.exact_outside;
        continue;
      }
      const double t = (mc.mean[k](c) - p.mean[k](c)) / (mc.sd[k](c) / std::sqrt(mc.runs));
      const double r = mc.sd[k](c) / p.sd[k](c);
      b.worst_t = std::max(b.worst_t, std::abs(t));
      b.worst_sd_lo = std::min(b.worst_sd_lo, r);
      b.worst_sd_hi = std::max(b.worst_sd_hi, r);
      if (!(std::abs(t) <= b.t_crit)) ++b.mean_outside;
      if (!(r >= b.sd_lo && r <= b.sd_hi)) ++b.sd_outside;
    }
  return b;
}

inline void print(const char* what, const MomentCheck& b) {
  std::printf("%s: mean %d of %d outside |t| <= %.3f (worst %.3f); sd %d of %d outside [%.3f, %.3f] "
              "of s/sigma (%.3f .. %.3f); deterministic %d, %d differ\n",
              what, b.mean_outside, b.tests - b.exact, b.t_crit, b.worst_t, b.sd_outside, b.tests - b.exact, b.sd_lo,
              b.sd_hi, b.worst_sd_lo, b.worst_sd_hi, b.exact, b.exact_outside);
}

// NED RMS per record: LinCov's true-error prediction (filter = false) or the filter's sigma.
inline std::vector<Eigen::Matrix<double, 9, 1>> predicted_rms(const LinCovResult& lc, const NominalPass& nom,
                                                              bool filter) {
  std::vector<Eigen::Matrix<double, 9, 1>> out;
  for (const LinCovRecord& r : lc.records) {
    const NedMoments m = ned_moments(r, nom.epochs[r.epoch].truth);
    out.push_back((filter ? m.filter : m.error).diagonal().cwiseSqrt());
  }
  return out;
}

struct BandCheck {
  int tests = 0;
  int outside = 0;
  double worst_ratio_lo = 1e300, worst_ratio_hi = 0.0;  // extreme ensemble / predicted ratios
  RmsBand band;
};

// Every (epoch from t_min, component) at family-wise level alpha, Bonferroni over all tests.
inline BandCheck band_check(const EnsembleRms& mc, const std::vector<Eigen::Matrix<double, 9, 1>>& pred,
                            double alpha, double t_min = 0.0) {
  BandCheck b;
  std::vector<std::size_t> epochs;
  for (std::size_t k = 0; k < mc.t.size(); ++k)
    if (mc.t[k] >= t_min) epochs.push_back(k);
  b.tests = static_cast<int>(epochs.size()) * 9;
  if (b.tests == 0 || pred.size() != mc.t.size()) return b;
  b.band = rms_ratio_band(mc.runs, alpha / b.tests);
  for (std::size_t k : epochs)
    for (int c = 0; c < 9; ++c) {
      const double ratio = mc.rms[k](c) / pred[k](c);
      b.worst_ratio_lo = std::min(b.worst_ratio_lo, ratio);
      b.worst_ratio_hi = std::max(b.worst_ratio_hi, ratio);
      if (!(ratio >= b.band.lo && ratio <= b.band.hi)) ++b.outside;
    }
  return b;
}

inline void print(const char* what, const BandCheck& b) {
  std::printf("%s: %d of %d outside the band [%.3f, %.3f] of RMS/predicted; ratios %.3f .. %.3f\n", what,
              b.outside, b.tests, b.band.lo, b.band.hi, b.worst_ratio_lo, b.worst_ratio_hi);
}

// Worst |true RMS - filter sigma| / sigma over every recorded state and epoch: zero (to rounding)
// when the filter's model matches the truth's, the defining property of a matched linear model.
inline double worst_rms_vs_sigma(const LinCovResult& lc) {
  double worst = 0.0;
  for (const LinCovRecord& r : lc.records)
    for (int i = 0; i < lc.n_states; ++i) {
      const double rms = std::sqrt(r.error_moment(i, i));
      const double sigma = std::sqrt(r.filter_covariance(i, i));
      worst = std::max(worst, std::abs(rms - sigma) / sigma);
    }
  return worst;
}

// A 60 s flight with turns (turn rate and specific force on several axes make scale factors and
// misalignments observable) on white GPS errors, truth IMU from montecarlo/grades/`grade_file`,
// tight coupling; `filter_tail` is appended to the [filter] table.
inline Scenario white_gps_turns_scenario(const std::string& name, const std::string& grade_file,
                                         const std::string& filter_tail) {
  const std::string text =
      "name = \"" + name + "\"\nseed = 11\n[imu]\nrate_hz = 100\ngrade_file = \"" + grade_file + "\"\n"
      "[trajectory]\nstart_lat_deg = 48\nstart_lon_deg = 11\nstart_height_m = 800\nspeed_mps = 80\n"
      "heading_deg = 10\n[[trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = 6\nduration_s = 30\n"
      "[[trajectory.segment]]\nkind = \"turn\"\nturn_rate_dps = -6\nduration_s = 30\n"
      "[gnss]\ngps_rate_hz = 1\niono = false\ntropo = false\nsat_clock = false\nmultipath = false\n"
      "tracking_noise_model = \"constant\"\ncode_sigma_m = 1.0\nrate_sigma_mps = 0.05\n"
      "[record]\nevery_n_gps_epochs = 1\n[filter]\ncoupling = \"tight\"\n" + filter_tail;
  return parse_scenario_string(text, name + ".toml", std::string(NAVMC_SOURCE_DIR) + "/montecarlo/grades");
}

}  // namespace navmc::lincov::testing
