#include "navmc/lincov/budget.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace navmc::lincov {

BudgetValues budget_values(const LinCovRecord& r, const NavState& truth) {
  const NedMoments m = ned_moments(r, truth);
  BudgetValues v{};
  v[kHorizontalPosition] = m.error(0, 0) + m.error(1, 1);
  v[kVerticalPosition] = m.error(2, 2);
  v[kHorizontalVelocity] = m.error(3, 3) + m.error(4, 4);
  v[kVerticalVelocity] = m.error(5, 5);
  v[kRoll] = m.error(6, 6);
  v[kPitch] = m.error(7, 7);
  v[kYaw] = m.error(8, 8);
  return v;
}

namespace {

// The budget quantities of the symmetrised product of two NED mean vectors (a b^T + b a^T) / 2.
BudgetValues mean_product_values(const Eigen::Matrix<double, 9, 1>& a, const Eigen::Matrix<double, 9, 1>& b) {
  const Eigen::Matrix<double, 9, 1> p = a.cwiseProduct(b);
  BudgetValues v{};
  v[kHorizontalPosition] = p(0) + p(1);
  v[kVerticalPosition] = p(2);
  v[kHorizontalVelocity] = p(3) + p(4);
  v[kVerticalVelocity] = p(5);
  v[kRoll] = p(6);
  v[kPitch] = p(7);
  v[kYaw] = p(8);
  return v;
}

bool deterministic(SourceGroup g) { return g == SourceGroup::kDeterministicImu || g == SourceGroup::kInitialFixed; }

}  // namespace

std::vector<BudgetTime> budget_times(const Scenario& s, const NominalPass& nominal, const std::vector<double>& at_s) {
  if (nominal.epochs.empty()) throw std::invalid_argument("budget: the nominal pass has no GPS epoch");
  const double dt = nominal.gps_interval;
  const double t_end = nominal.epochs.back().t;
  std::vector<BudgetTime> out;
  const auto snap = [&](double t) { return std::clamp(std::round(t / dt) * dt, 0.0, t_end); };
  int o = 0;
  for (const OutageConfig& oc : s.gnss.outages) {
    ++o;
    if (oc.duration <= 0.0) continue;
    // Active for start <= t < start + duration: the last denied epoch is one interval earlier.
    out.push_back({snap(oc.start + oc.duration - dt), "end of outage " + std::to_string(o)});
  }
  for (double t : at_s) {
    if (!(t >= 0.0 && t <= t_end + 0.5 * dt))
      throw std::invalid_argument("budget: --at-s " + std::to_string(t) + " is outside the run [0, " +
                                  std::to_string(t_end) + "] s");
    out.push_back({snap(t), "requested"});
  }
  out.push_back({t_end, "end of run"});
  std::stable_sort(out.begin(), out.end(), [](const BudgetTime& a, const BudgetTime& b) { return a.t < b.t; });
  std::vector<BudgetTime> merged;
  for (const BudgetTime& b : out) {
    if (!merged.empty() && std::abs(merged.back().t - b.t) < 0.5 * dt) merged.back().reason += ", " + b.reason;
    else merged.push_back(b);
  }
  return merged;
}

void add_record_epochs(NominalPass& nominal, const std::vector<BudgetTime>& times) {
  for (const BudgetTime& b : times) {
    const auto it = std::min_element(nominal.epochs.begin(), nominal.epochs.end(), [&](const NominalEpoch& x, const NominalEpoch& y) {
      return std::abs(x.t - b.t) < std::abs(y.t - b.t);
    });
    it->record = true;
  }
}

Budget compute_budget(const Scenario& s, const NominalPass& nominal, const std::vector<BudgetTime>& times,
                      bool split_axes) {
  Budget b;
  b.times = times;
  const LinCovResult all = run_lincov(s, nominal);
  std::vector<Eigen::Matrix<double, 9, 1>> all_mean;
  for (const LinCovRecord& r : all.records) {
    b.t.push_back(r.t);
    b.total.push_back(budget_values(r, nominal.epochs[r.epoch].truth));
    all_mean.push_back(ned_moments(r, nominal.epochs[r.epoch].truth).mean);
  }
  for (const BudgetTime& bt : times) {
    const auto it = std::min_element(b.t.begin(), b.t.end(), [&](double x, double y) { return std::abs(x - bt.t) < std::abs(y - bt.t); });
    b.time_record.push_back(static_cast<std::size_t>(it - b.t.begin()));
  }
  std::vector<BudgetValues> sum(b.t.size(), BudgetValues{});
  static constexpr std::array<const char*, 3> kAxis = {"x", "y", "z"};
  for (const SourceGroupInfo& g : kSourceGroups) {
    const bool split = split_axes && splits_by_axis(g.id);
    for (int axis = split ? 0 : -1; axis < (split ? 3 : 0); ++axis) {
      const LinCovResult one = run_lincov(s, nominal, only(g.id), EarthModel::wgs84(), axis);
      std::vector<BudgetValues> v;
      bool nonzero = false;
      for (std::size_t k = 0; k < one.records.size(); ++k) {
        const NavState& truth = nominal.epochs[one.records[k].epoch].truth;
        // A deterministic group's pass holds m_g m_g^T only; its share of the total mean square
        // m^T m is m_g^T m (the shares of all groups add up to it; m_g^T m_g when it is alone).
        v.push_back(deterministic(g.id) ? mean_product_values(ned_moments(one.records[k], truth).mean, all_mean[k])
                                        : budget_values(one.records[k], truth));
        for (std::size_t q = 0; q < kBudgetQuantities; ++q) {
          sum[k][q] += v.back()[q];
          nonzero = nonzero || v.back()[q] != 0.0;
        }
      }
      if (!nonzero) continue;
      b.groups.push_back(g.id);
      b.axis.push_back(axis);
      const auto a = static_cast<std::size_t>(axis < 0 ? 0 : axis);
      b.keys.push_back(axis < 0 ? std::string(g.key) : std::string(g.key) + "_" + kAxis[a]);
      b.labels.push_back(axis < 0 ? std::string(g.label) : std::string(g.label) + ", " + kAxis[a] + " axis");
      b.contribution.push_back(std::move(v));
    }
  }
  for (std::size_t k = 0; k < b.t.size(); ++k)
    for (std::size_t q = 0; q < kBudgetQuantities; ++q) {
      const double tot = b.total[k][q];
      if (tot > 0.0) b.max_sum_error = std::max(b.max_sum_error, std::abs(sum[k][q] - tot) / tot);
    }
  return b;
}

}  // namespace navmc::lincov
