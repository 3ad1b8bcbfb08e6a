#pragma once
// Private to src/lincov: one LinCov pass (lincov.hpp), the second-moment recursion of
// z = [eps; u; r] beside the filter's covariance P_f. lincov_pass.cpp holds the recursion,
// range_states.cpp the per-satellite r states (truth GPS errors and the augmented filter's
// range-error channels: admission, hold, removal and their transition).

#include "augmented_state.hpp"

#include "navmc/filter/range_error_model.hpp"
#include "navmc/lincov/lincov.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace navmc::lincov::detail {

// A state of the r part of z, for one satellite: either a truth GPS error (unit-variance
// Gauss-Markov state of table source `source`), or the estimation error of one of the augmented
// filter's range-error states (`channel`: e = r_hat - c x, x the truth state of the same satellite
// and source, c its sigma, 0 when the truth has no such state; `source` indexes fsrc_).
struct RangeSlot {
  int prn;
  int source;
  bool channel = false;
  double c = 0.0;             // channel: the truth coefficient (m)
  double last_tracked = 0.0;  // channel: the filter's hold rule (s)
};

class Pass {
 public:
  Pass(const Scenario& s, const NominalPass& nom, const SourceMask& mask, const EarthModel& earth, int imu_axis)
      : s_(s), nom_(nom), mask_(mask), earth_(earth), axis_(imu_axis), truth_(detail::describe_truth(s)), nf_(truth_.n_f),
        nbase_(truth_.n_base), tight_(nbase_ == state::kNx) {
    for (const UComponent& u : truth_.imu)
      if (in_u(u)) u_.push_back(u);
    nu_ = static_cast<int>(u_.size());
    for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
      gps_on_[e] = truth_.gps_active[e] && on(detail::gps_group(e));
      gps_phi_[e] = gps_on_[e] ? std::exp(-nom_.gps_interval / truth_.gps_tau[e]) : 0.0;
    }
    if (tight_ && s.filter.range_errors.estimated) n_fsrc_ = filter::range_error_sources(s.filter.range_errors, fsrc_);
    initialise();
  }

  LinCovResult run();

 private:
  bool on(SourceGroup g) const { return has(mask_, g); }
  // The random part of an IMU component is on: its group is, and its body axis when split.
  bool on_u(const UComponent& u) const { return on(u.random_group) && (axis_ < 0 || u.c.row == axis_); }
  bool axis_on(std::size_t i) const { return axis_ < 0 || static_cast<int>(i) == axis_; }
  // Whether an IMU component gets a u state in this pass (same order as truth_.imu).
  bool in_u(const UComponent& u) const {
    return u.kept && (on_u(u) || (u.c.mean != 0.0 && on(SourceGroup::kDeterministicImu)));
  }
  int n() const { return static_cast<int>(C_.rows()); }
  void initialise();
  void propagate(const NominalInterval& iv);
  Eigen::MatrixXd propagate_filter(const NominalInterval& iv);
  void continuous_noise(const NominalInterval& iv, Eigen::MatrixXd& Qc, std::vector<int>& sub) const;
  void update(const NominalEpoch& ep);
  void tight_update(const NominalEpoch& ep);
  void loose_update(const NominalEpoch& ep);
  void add_noise_states(const NominalEpoch& ep);
  void scalar_update(const Eigen::VectorXd& h, double R_f, double R_true);
  void add_range_states(const NominalEpoch& ep);
  void admit_channels(const NominalEpoch& ep);
  void add_channel(int prn, int fs, double t);
  void drop_range_states(std::int64_t epoch_index);
  void keep_range_states(const std::vector<bool>& keep);
  int truth_slot(int prn, std::size_t source) const;
  void refresh_channels();
  void propagate_channels(double T);
  void lsq_initialise();
  void drop_noise_states();

  const Scenario& s_;
  const NominalPass& nom_;
  SourceMask mask_;
  const EarthModel& earth_;
  int axis_;  // -1: all IMU axes; 0..2: only that body axis of the IMU groups
  TruthDescription truth_;
  int nf_;     // filter states (the eps part of z)
  int nbase_;  // recorded base states: 17 (tight) or 15 (loose, INS-only)
  bool tight_;
  int nu_ = 0;
  std::vector<UComponent> u_;
  std::vector<RangeSlot> r_;
  // The augmented filter's range-error sources (none: no channels) and the z index of each of its
  // channel states, in the order of their rows in Pf_ after the nf_ core states.
  std::array<filter::RangeErrorSourceModel, kGpsErrorSourceCount> fsrc_{};
  int n_fsrc_ = 0;
  std::vector<int> ch_z_;
  std::array<bool, kGpsErrorSourceCount> gps_on_{};
  std::array<double, kGpsErrorSourceCount> gps_phi_{};
  Eigen::MatrixXd C_;   // E[z z^T]
  Eigen::VectorXd m_;   // E[z]: the deterministic part, through the same maps without noise
  Eigen::MatrixXd Pf_;  // filter covariance: nf_ core states, then the channels (ch_z_)
  int max_aug_ = 0;
  // filter.init = "lsq": the t = 0 tracking noise of every satellite (pseudorange, rate), the last
  // n_noise_ states of z until the t = 0 update has used it (it is in the fix and in that update).
  int n_noise_ = 0;
};

}  // namespace navmc::lincov::detail
