// Per-state consistency at the checkpoints: normalised variance ratio (1/N) sum (e/sigma)^2
// against chi2(N)/N and the mean-error t-test, Bonferroni over states x checkpoints; plus the
// time-mean ratios and the filter's sigma reduction (observability caveat) for the report.
#include "cell_parts.hpp"

#include <cmath>

namespace navmc::analysis::detail {
namespace {

// Biases and the optional blocks (scale factors, ...: constants the filter learns only through
// motion) are the states whose sigma may stay near its initial value.
bool is_bias_state(int j) { return (j >= state::kBa && j < state::kClkBias) || j >= state::kNx; }

}  // namespace

StateRatioPass::StateRatioPass(int epochs, int n_states, int width)
    : sum_z2(static_cast<std::size_t>(epochs) * static_cast<std::size_t>(width), 0.0),
      n_z2(static_cast<std::size_t>(epochs), 0),
      n_(n_states),
      w_(width) {}

void StateRatioPass::add(const RunHistory& h, int epochs) {
  std::array<double, kMaxRecordedStates> z2{};
  const auto w = static_cast<std::size_t>(w_), hw = static_cast<std::size_t>(h.width);
  for (int k = 0; k < epochs; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    bool finite = true;
    for (int j = 0; j < n_; ++j) {
      const double z = h.error[kk * hw + static_cast<std::size_t>(j)] / h.sigma[kk * hw + static_cast<std::size_t>(j)];
      finite = finite && std::isfinite(z);
      z2[static_cast<std::size_t>(j)] = z * z;
    }
    if (!finite) continue;  // a run enters an epoch's ratio with all its states or not at all
    for (int j = 0; j < n_; ++j) sum_z2[kk * w + static_cast<std::size_t>(j)] += z2[static_cast<std::size_t>(j)];
    ++n_z2[kk];
  }
}

std::vector<StateConsistency> state_checks(const CellStats& st, const StateRatioPass* pass, const CellInfo& cell,
                                           const std::vector<Checkpoint>& cps, double alpha) {
  const int E = st.epochs(), n = cell.n_states;
  const auto kNx = static_cast<std::size_t>(st.width);
  const int n_checks = static_cast<int>(cps.size()) * n;
  const double alpha_state = n_checks > 0 ? alpha / n_checks : alpha;
  std::vector<StateConsistency> out;
  for (int j = 0; j < n; ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    StateConsistency sc;
    sc.name = cell.state_names.at(jj);
    sc.unit = cell.state_units.at(jj);
    const double v0 = E ? st.variance_mean[jj] : kNaN;
    const double v1 = E ? st.variance_mean[static_cast<std::size_t>(E - 1) * kNx + jj] : kNaN;
    sc.sigma_reduction = std::sqrt(v1 / v0);
    sc.weakly_observable = is_bias_state(j) && !(sc.sigma_reduction <= 0.5);
    double s_norm = 0.0, s_raw = 0.0;
    int c_norm = 0, c_raw = 0;
    for (int k = 0; k < E; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k), i = kk * kNx + jj;
      const double raw = st.error_std[i] * st.error_std[i] / st.variance_mean[i];
      if (std::isfinite(raw)) {
        s_raw += raw;
        ++c_raw;
      }
      if (pass && pass->n_z2[kk] > 0) {
        s_norm += pass->sum_z2[i] / pass->n_z2[kk];
        ++c_norm;
      }
    }
    sc.mean_raw_ratio = c_raw ? s_raw / c_raw : kNaN;
    sc.mean_normalized_ratio = c_norm ? s_norm / c_norm : kNaN;
    std::vector<Verdict> vv;
    bool ratio_ok = true, t_ok = true;
    for (const Checkpoint& cp : cps) {
      const std::size_t k = static_cast<std::size_t>(cp.epoch), i = k * kNx + jj;
      const int N = static_cast<int>(st.count[k]);
      if (N < 2) continue;
      StateCheck chk;
      chk.t = st.time[k];
      chk.checkpoint = cp.name;
      const double raw = st.error_std[i] * st.error_std[i] / st.variance_mean[i];
      if (pass && pass->n_z2[k] > 0)
        chk.ratio = variance_ratio(pass->sum_z2[i], pass->n_z2[k], raw, alpha_state);
      else  // summary store: the stored ensemble variance over the mean filter variance
        chk.ratio = variance_ratio(raw * N, N, raw, alpha_state);
      chk.ttest = mean_t_test(st.error_mean[i], st.error_std[i], N, alpha_state);
      if (chk.ratio.verdict != Verdict::kConsistent) {
        ratio_ok = false;
        vv.push_back(chk.ratio.verdict);
      }
      t_ok = t_ok && chk.ttest.passed;
      sc.checks.push_back(chk);
    }
    const bool evaluated = !sc.checks.empty();
    sc.ratio_verdict = evaluated ? combine(vv) : Verdict::kNoVerdict;
    sc.ratio_passed = evaluated && ratio_ok;
    sc.t_passed = evaluated && t_ok;
    out.push_back(std::move(sc));
  }
  return out;
}

}  // namespace navmc::analysis::detail
