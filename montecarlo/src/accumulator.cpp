#include "navmc/montecarlo/accumulator.hpp"

#include <algorithm>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace navmc::mc {
namespace {

// One Welford step of the mean only.
inline void mean_step(double& mean, double x, double n) { mean += (x - mean) / n; }
// One Welford step of mean and M2.
inline void welford_step(double& mean, double& m2, double x, double n) {
  const double d = x - mean;
  mean += d / n;
  m2 += d * (x - mean);
}

}  // namespace

std::vector<std::string> accumulator_column_names(const AccLayout& l, const std::vector<std::string>& block_names) {
  std::vector<std::string> names(static_cast<std::size_t>(l.width()));
  const auto at = [&](int c) -> std::string& { return names[static_cast<std::size_t>(c)]; };
  at(kAccCount) = "count";
  for (int j = 0; j < l.nx; ++j) {
    at(l.err_mean() + j) = "error_mean[" + std::to_string(j) + "]";
    at(l.err_m2() + j) = "error_m2[" + std::to_string(j) + "]";
    at(l.var_mean() + j) = "variance_mean[" + std::to_string(j) + "]";
  }
  at(l.nees_mean()) = "nees_mean";
  for (int b = 0; b < l.nb; ++b) {
    const auto bi = static_cast<std::size_t>(b);
    const std::string name = bi < block_names.size() ? block_names[bi]
                             : b < kNeesBlocks        ? std::string(kNeesBlockNames[bi])
                                                      : std::to_string(b);
    at(l.block_mean() + b) = "nees_block_mean[" + name + "]";
  }
  at(l.nis_mean()) = "nis_mean";
  at(l.nis_sum()) = "nis_sum";
  at(l.nis_dof_sum()) = "nis_dof_sum";
  for (int j = 0; j < kNedComponents; ++j) {
    at(l.ned_mean() + j) = "ned_error_mean[" + std::to_string(j) + "]";
    at(l.ned_m2() + j) = "ned_error_m2[" + std::to_string(j) + "]";
  }
  return names;
}

void EnsembleAccumulator::add(const RunResult& run) {
  if (run.status != RunStatus::kOk) return;
  const int n_rec = static_cast<int>(run.records.size());
  if (n_rec > 0) {
    const EpochRecord& r0 = run.records.front();
    const AccLayout l{static_cast<int>(r0.error.size()), static_cast<int>(r0.block_nees.size())};
    if (data_.empty()) layout_ = l;
    else if (!(l == layout_))
      throw std::invalid_argument("accumulator: a run with " + std::to_string(l.nx) + " state columns and " +
                                  std::to_string(l.nb) + " NEES blocks in a cell of " + std::to_string(layout_.nx) +
                                  " and " + std::to_string(layout_.nb));
  }
  ++runs_;
  const AccLayout& L = layout_;
  const auto w = static_cast<std::size_t>(L.width());
  if (n_rec > epochs()) data_.resize(static_cast<std::size_t>(n_rec) * w, 0.0);
  for (int k = 0; k < n_rec; ++k) {
    const EpochRecord& r = run.records[static_cast<std::size_t>(k)];
    double* row = data_.data() + static_cast<std::size_t>(k) * w;
    const double n = (row[kAccCount] += 1.0);
    for (int j = 0; j < L.nx; ++j) {
      welford_step(row[L.err_mean() + j], row[L.err_m2() + j], r.error(j), n);
      mean_step(row[L.var_mean() + j], r.sigma(j) * r.sigma(j), n);
    }
    mean_step(row[L.nees_mean()], r.nees, n);
    for (int b = 0; b < L.nb; ++b) mean_step(row[L.block_mean() + b], r.block_nees(b), n);
    mean_step(row[L.nis_mean()], r.nis, n);
    row[L.nis_sum()] += r.nis;
    row[L.nis_dof_sum()] += r.nis_dof;
    for (int j = 0; j < 3; ++j) {
      welford_step(row[L.ned_mean() + kNedPosNorth + j], row[L.ned_m2() + kNedPosNorth + j], r.pos_error_ned(j), n);
      welford_step(row[L.ned_mean() + kNedVelNorth + j], row[L.ned_m2() + kNedVelNorth + j], r.vel_error_ned(j), n);
      welford_step(row[L.ned_mean() + kNedRoll + j], row[L.ned_m2() + kNedRoll + j], r.att_error_rpy_deg(j), n);
    }
  }
}

double EnsembleAccumulator::rms(int epoch, int mean_col, int m2_col, int j) const {
  const double n = at(epoch, kAccCount);
  if (n <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  const double m = at(epoch, mean_col + j);
  return std::sqrt(m * m + at(epoch, m2_col + j) / n);
}

double EnsembleAccumulator::std_dev(int epoch, int m2_col, int j) const {
  const double n = at(epoch, kAccCount);
  if (n < 2.0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(at(epoch, m2_col + j) / (n - 1.0));
}

void EnsembleAccumulator::restore(std::vector<double> raw, std::int64_t runs, AccLayout layout) {
  if (raw.size() % static_cast<std::size_t>(layout.width()) != 0) throw std::invalid_argument("accumulator: bad raw size");
  layout_ = layout;
  data_ = std::move(raw);
  runs_ = runs;
}

NamedStatistics named_statistics(const EnsembleAccumulator& acc, std::size_t E) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const AccLayout& L = acc.layout();
  const auto nx = static_cast<std::size_t>(L.nx), nb = static_cast<std::size_t>(L.nb);
  constexpr std::size_t nn = kNedComponents;
  NamedStatistics s;
  s.count.assign(E, 0);
  s.nis_dof_sum.assign(E, 0);
  s.nis_sum.assign(E, 0.0);
  for (std::vector<double>* v : {&s.error_mean, &s.error_rms, &s.error_std, &s.variance_mean}) v->assign(E * nx, nan);
  for (std::vector<double>* v : {&s.nees_mean, &s.nis_mean, &s.horizontal_rms}) v->assign(E, nan);
  s.nees_block_mean.assign(E * nb, nan);
  for (std::vector<double>* v : {&s.ned_mean, &s.ned_rms, &s.ned_std}) v->assign(E * nn, nan);
  const std::size_t reached = std::min(E, static_cast<std::size_t>(acc.epochs()));
  for (std::size_t k = 0; k < reached; ++k) {
    const int e = static_cast<int>(k);
    const double n = acc.at(e, kAccCount);
    s.count[k] = static_cast<std::int64_t>(n);
    s.nis_sum[k] = acc.at(e, L.nis_sum());
    s.nis_dof_sum[k] = static_cast<std::int64_t>(acc.at(e, L.nis_dof_sum()));
    if (n <= 0.0) continue;
    for (std::size_t j = 0; j < nx; ++j) {
      const int jj = static_cast<int>(j);
      s.error_mean[k * nx + j] = acc.at(e, L.err_mean() + jj);
      s.error_rms[k * nx + j] = acc.rms(e, L.err_mean(), L.err_m2(), jj);
      s.error_std[k * nx + j] = acc.std_dev(e, L.err_m2(), jj);
      s.variance_mean[k * nx + j] = acc.at(e, L.var_mean() + jj);
    }
    s.nees_mean[k] = acc.at(e, L.nees_mean());
    for (std::size_t b = 0; b < nb; ++b) s.nees_block_mean[k * nb + b] = acc.at(e, L.block_mean() + static_cast<int>(b));
    s.nis_mean[k] = acc.at(e, L.nis_mean());
    for (std::size_t j = 0; j < nn; ++j) {
      const int jj = static_cast<int>(j);
      s.ned_mean[k * nn + j] = acc.at(e, L.ned_mean() + jj);
      s.ned_rms[k * nn + j] = acc.rms(e, L.ned_mean(), L.ned_m2(), jj);
      s.ned_std[k * nn + j] = acc.std_dev(e, L.ned_m2(), jj);
    }
    s.horizontal_rms[k] = std::hypot(s.ned_rms[k * nn + kNedPosNorth], s.ned_rms[k * nn + kNedPosEast]);
  }
  return s;
}

}  // namespace navmc::mc
