#include "navmc/run/recorded_states.hpp"

#include <array>
#include <stdexcept>
#include <string_view>

namespace navmc {
namespace {

// One optional block: its Layout name and its error from the filter's estimate and the run's
// IMU truth. The IMU model is measured = (I + S + M) true + b + n (imu_error_model.hpp) with
// S diagonal and M off-diagonal, so S = diag(matrix) - I.
struct OptionalBlockTruth {
  std::string_view name;
  Eigen::Vector3d (*error)(const filter::AugmentedTcEkf&, const ImuRunErrors&);
};
constexpr std::array<OptionalBlockTruth, 2> kOptionalBlockTruth = {{
    {"accel_scale_factor",
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t) -> Eigen::Vector3d {
       return f.scale_factors().s_a - (t.accel_matrix.diagonal().array() - 1.0).matrix();
     }},
    {"gyro_scale_factor",
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t) -> Eigen::Vector3d {
       return f.scale_factors().s_g - (t.gyro_matrix.diagonal().array() - 1.0).matrix();
     }},
}};

}  // namespace

state::Layout recorded_layout(const Scenario& s) {
  if (s.coupling != Coupling::kTight) return state::Layout::inertial();
  if (s.filter.has_augmented_states()) return filter::AugmentedTcEkf::layout_of(s.filter);
  return state::Layout::tightly_coupled();
}

void optional_block_errors(const state::Layout& layout, const filter::AugmentedTcEkf& filter,
                           const ImuRunErrors& truth, RecordVec& e) {
  for (const state::LayoutBlock& b : layout.blocks()) {
    if (b.offset < state::kNx) continue;
    const OptionalBlockTruth* entry = nullptr;
    for (const OptionalBlockTruth& t : kOptionalBlockTruth)
      if (t.name == b.name) entry = &t;
    if (!entry || b.size != 3)
      throw std::logic_error("run engine: no truth for the recorded state block '" + b.name +
                             "' (src/run/recorded_states.cpp)");
    e.segment<3>(b.offset) = entry->error(filter, truth);
  }
}

}  // namespace navmc
