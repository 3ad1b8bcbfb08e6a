// Li & Zhao (2006) credibility at the checkpoints: inclination indicator II (two-sided) and
// non-credibility index NCI (one-sided) against a simulated null for the same N and n. Needs a
// second pass over the ok runs: gamma_i = 10 log10(NEES_i / e_i^T Sigma^-1 e_i) with Sigma the
// ensemble MSE matrix of the first pass.
#include "cell_parts.hpp"

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>

namespace navmc::analysis::detail {

MsePass::MsePass(int epochs, int n_states)
    : mse(static_cast<std::size_t>(epochs) * static_cast<std::size_t>(n_states * n_states), 0.0),
      n_mse(static_cast<std::size_t>(epochs), 0),
      n_(n_states) {}

void MsePass::add(const RunHistory& h, int epochs) {
  const std::size_t nn = static_cast<std::size_t>(n_ * n_);
  for (int k = 0; k < epochs; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double* e = &h.error[kk * static_cast<std::size_t>(h.width)];
    const double* s = &h.sigma[kk * static_cast<std::size_t>(h.width)];
    bool finite = true;
    for (int j = 0; j < n_; ++j) finite = finite && std::isfinite(e[j] / s[j]);
    if (!finite) continue;
    double* m = &mse[kk * nn];
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) m[i * n_ + j] += e[i] * e[j];
    ++n_mse[kk];
  }
}

namespace {

struct GammaSums {
  std::vector<double> sum, sum_abs;
  std::vector<int> count;
};

// Second pass: sum of gamma_i and |gamma_i| per epoch over the ok runs.
GammaSums gamma_sums(const CampaignFile& file, const CellInfo& cell, int k0, const std::vector<int>& ok,
                     const MsePass& pass, int E, int n) {
  const std::size_t nn = static_cast<std::size_t>(n * n);
  std::vector<Eigen::MatrixXd> L(static_cast<std::size_t>(E));
  std::vector<bool> good(static_cast<std::size_t>(E), false);
  for (std::size_t k = 0; k < static_cast<std::size_t>(E); ++k) {
    if (pass.n_mse[k] <= n) continue;
    const Eigen::MatrixXd S = Eigen::Map<const Eigen::MatrixXd>(&pass.mse[k * nn], n, n) /
                              static_cast<double>(pass.n_mse[k]);
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success) continue;
    L[k] = llt.matrixL();
    good[k] = true;
  }
  GammaSums g{std::vector<double>(static_cast<std::size_t>(E), 0.0),
              std::vector<double>(static_cast<std::size_t>(E), 0.0), std::vector<int>(static_cast<std::size_t>(E), 0)};
  RunFields fields;
  fields.sigma = false;
  fields.ned = false;
  for (int r : ok) {
    const RunHistory h = read_window(file, cell, r, fields, k0);
    const int K = std::min(h.epochs, E);
    for (std::size_t k = 0; k < static_cast<std::size_t>(K); ++k) {
      if (!good[k]) continue;
      const Eigen::Map<const Eigen::VectorXd> e(&h.error[k * static_cast<std::size_t>(h.width)], n);
      if (!e.allFinite()) continue;
      const Eigen::VectorXd w = L[k].triangularView<Eigen::Lower>().solve(e);
      const double gamma = 10.0 * std::log10(h.nees[k] / w.squaredNorm());
      if (!std::isfinite(gamma)) continue;
      g.sum[k] += gamma;
      g.sum_abs[k] += std::abs(gamma);
      ++g.count[k];
    }
  }
  return g;
}

}  // namespace

CredibilitySummary credibility_check(const CampaignFile& file, const CellInfo& cell, int k0, const std::vector<int>& ok,
                                     const CellStats& st, const MsePass* pass, const std::vector<Checkpoint>& cps,
                                     const AnalysisOptions& opt, double alpha, const std::string& histories_missing) {
  CredibilitySummary cr;
  const int E = st.epochs(), n = cell.n_states, N = static_cast<int>(ok.size());
  if (!pass) {
    cr.why_not = histories_missing;
    return cr;
  }
  if (N <= n) {
    cr.why_not = fmt::format("needs more ok runs than states ({} ok runs, {} states)", N, n);
    return cr;
  }
  cr.available = true;
  cr.null = credibility_null(N, n, opt.credibility_replicates);
  const GammaSums g = gamma_sums(file, cell, k0, ok, *pass, E, n);
  double s_ii = 0.0, s_nci = 0.0;
  int c = 0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(E); ++k) {
    if (g.count[k] == 0) continue;
    cr.t.push_back(st.time[k]);
    cr.ii.push_back(g.sum[k] / g.count[k]);
    cr.nci.push_back(g.sum_abs[k] / g.count[k]);
    s_ii += cr.ii.back();
    s_nci += cr.nci.back();
    ++c;
  }
  cr.mean_ii = c ? s_ii / c : kNaN;
  cr.mean_nci = c ? s_nci / c : kNaN;
  const double alpha_cp = alpha / std::max<double>(1.0, static_cast<double>(cps.size()));
  std::vector<Verdict> vv;
  bool all_ok = true;
  for (const Checkpoint& cp : cps) {
    const std::size_t k = static_cast<std::size_t>(cp.epoch);
    if (g.count[k] == 0) continue;
    CredibilityCheck chk;
    chk.t = st.time[k];
    chk.checkpoint = cp.name;
    chk.value.ii_db = g.sum[k] / g.count[k];
    chk.value.nci_db = g.sum_abs[k] / g.count[k];
    chk.value.n = g.count[k];
    chk.value.valid = true;
    // Two tests share the checkpoint's alpha: II two-sided, NCI one-sided.
    chk.ii_band = cr.null.ii_band(alpha_cp / 2.0);
    chk.nci_upper = cr.null.nci_upper(alpha_cp / 2.0);
    const Verdict v = classify(chk.value.ii_db, chk.ii_band);
    chk.passed = v == Verdict::kConsistent && chk.value.nci_db <= chk.nci_upper;
    if (!chk.passed) {
      vv.push_back(v != Verdict::kConsistent ? v
                                             : (chk.value.ii_db >= 0.0 ? Verdict::kOptimistic : Verdict::kPessimistic));
      all_ok = false;
    }
    cr.checks.push_back(chk);
  }
  if (cr.checks.empty()) {
    cr.why_not = "no checkpoint epoch had a usable ensemble MSE matrix";
    return cr;
  }
  cr.verdict = combine(vv);
  cr.passed = all_ok;
  return cr;
}

}  // namespace navmc::analysis::detail
