#include "navmc/run/ensemble_consistency.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace navmc {

ChiSquareBand pooled_chi_square_band(long long total_dof, double alpha) {
  if (total_dof <= 0 || !(alpha > 0.0 && alpha < 1.0))
    throw std::invalid_argument("pooled_chi_square_band: need dof > 0 and 0 < alpha < 1");
  const boost::math::chi_squared dist(static_cast<double>(total_dof));
  return {boost::math::quantile(dist, alpha / 2.0) / static_cast<double>(total_dof),
          boost::math::quantile(boost::math::complement(dist, alpha / 2.0)) /
              static_cast<double>(total_dof)};
}

ChiSquareBand mean_chi_square_band(int n_samples, int dof, double alpha) {
  const ChiSquareBand per_dof =
      pooled_chi_square_band(static_cast<long long>(n_samples) * dof, alpha);
  return {per_dof.lo * dof, per_dof.hi * dof};
}

namespace {

void check_runs(std::span<const RunResult> runs) {
  if (runs.empty()) throw std::invalid_argument("ensemble test: no runs");
  for (const RunResult& r : runs) {
    if (r.status != RunStatus::kOk)
      throw std::invalid_argument(fmt::format("ensemble test: run {} is {}: {}", r.run_index,
                                              to_string(r.status), r.reason));
    if (r.records.size() != runs[0].records.size())
      throw std::invalid_argument("ensemble test: runs have different numbers of records");
  }
}

void finish(EnsembleTest& test) {
  test.epochs = static_cast<int>(test.per_epoch.size());
  double worst = 0.0;
  for (const EpochConsistency& e : test.per_epoch) {
    if (!e.inside) ++test.outside;
    // Distance outside the band as a log ratio, so optimistic and pessimistic compare fairly.
    const double excess = e.value > e.band.hi ? std::log(e.value / e.band.hi)
                          : e.value < e.band.lo ? std::log(e.band.lo / e.value)
                                                : 0.0;
    if (excess > worst) {
      worst = excess;
      test.worst_ratio = e.value > e.band.hi ? e.value / e.band.hi : e.value / e.band.lo;
      test.worst_t = e.t;
    }
  }
}

}  // namespace

EnsembleTest ensemble_nees_test(std::span<const RunResult> runs, int block, double family_alpha) {
  check_runs(runs);
  const int n_states = runs[0].n_states;
  EnsembleTest test;
  test.family_alpha = family_alpha;
  int dof = n_states;
  if (block < 0) {
    test.name = fmt::format("NEES ({} states)", n_states);
  } else {
    dof = block == kNeesClk ? 2 : 3;
    test.name = fmt::format("NEES {}", kNeesBlockNames[static_cast<std::size_t>(block)]);
  }
  const std::size_t K = runs[0].records.size();
  const int N = static_cast<int>(runs.size());
  const ChiSquareBand band = mean_chi_square_band(N, dof, family_alpha / static_cast<double>(K));
  for (std::size_t k = 0; k < K; ++k) {
    double sum = 0.0;
    for (const RunResult& r : runs) {
      const EpochRecord& rec = r.records[k];
      sum += block < 0 ? rec.nees : rec.block_nees[static_cast<std::size_t>(block)];
    }
    EpochConsistency e;
    e.t = runs[0].records[k].t;
    e.value = sum / N;
    e.band = band;
    e.inside = std::isfinite(e.value) && e.value >= band.lo && e.value <= band.hi;
    test.per_epoch.push_back(e);
  }
  finish(test);
  return test;
}

EnsembleTest ensemble_nis_test(std::span<const RunResult> runs, double family_alpha) {
  check_runs(runs);
  EnsembleTest test;
  test.name = "NIS (pooled per epoch)";
  test.family_alpha = family_alpha;
  const std::size_t K = runs[0].records.size();
  std::vector<std::size_t> used;
  for (std::size_t k = 0; k < K; ++k) {
    long long dof = 0;
    for (const RunResult& r : runs) dof += r.records[k].nis_dof;
    if (dof > 0) used.push_back(k);
  }
  for (std::size_t k : used) {
    double sum = 0.0;
    long long dof = 0;
    for (const RunResult& r : runs) {
      sum += r.records[k].nis;
      dof += r.records[k].nis_dof;
    }
    EpochConsistency e;
    e.t = runs[0].records[k].t;
    e.value = sum / static_cast<double>(dof);
    e.band = pooled_chi_square_band(dof, family_alpha / static_cast<double>(used.size()));
    e.inside = e.value >= e.band.lo && e.value <= e.band.hi;
    test.per_epoch.push_back(e);
  }
  finish(test);
  return test;
}

}  // namespace navmc
