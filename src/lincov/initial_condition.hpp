#pragma once
// Private to src/lincov: the filter's initial estimation error as the Monte Carlo run forms it
// (src/run/single_run.cpp), in the filter layout: which components `[filter.initial_error]` fixes
// (deterministic, replacing the P0 draw) and their values.

#include "navmc/earth/earth_model.hpp"
#include "navmc/filter/state_layout.hpp"
#include "navmc/ins/nav_state.hpp"
#include "navmc/run/scenario.hpp"

#include <array>

namespace navmc::lincov::detail {

struct FixedInitialError {
  state::StateVec value = state::StateVec::Zero();  ///< eps(0) of the fixed components (SI, e-frame)
  std::array<bool, state::kNx> fixed{};             ///< per filter state: fixed (not drawn)
  bool any() const {
    for (bool f : fixed)
      if (f) return true;
    return false;
  }
};

/// The fixed part of eps(0) at the true initial state `truth0`. Bias errors are b_hat - b_true:
/// the run starts its bias estimate at b_true + fix, so eps_b(0) = fix whatever the truth bias.
FixedInitialError fixed_initial_error(const InitialErrorSpec& spec, const NavState& truth0, const EarthModel& earth);

}  // namespace navmc::lincov::detail
