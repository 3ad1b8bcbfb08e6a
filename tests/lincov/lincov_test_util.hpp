#pragma once
// Shared by the LinCov tests: a seeded in-memory Monte Carlo ensemble and the chi-square band
// comparison of its NED RMS against a predicted RMS (LinCov's, or the filter's own sigma).
#include "navmc/lincov/lincov.hpp"
#include "navmc/lincov/sampling_band.hpp"
#include "navmc/run/single_run.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

}  // namespace navmc::lincov::testing
