#include "navmc/run/recorded_states.hpp"

#include <array>
#include <stdexcept>
#include <string_view>

namespace navmc {
namespace {

// One optional block: its Layout name, size and its error from the filter's estimate and the
// run's IMU truth. The IMU model is measured = (I + S + M) true + b + n (imu_error_model.hpp) with
// S diagonal and M off-diagonal, so S = diag(matrix) - I and M = the matrix's off-diagonal
// elements (misalignment states in filter::kMisalignmentElements order).
struct OptionalBlockTruth {
  std::string_view name;
  int size;
  void (*error)(const filter::AugmentedTcEkf&, const ImuRunErrors&, RecordVec& e, int offset);
};

void put_misalignment(const Eigen::Matrix3d& estimate, const Eigen::Matrix3d& truth, RecordVec& e, int offset) {
  for (int k = 0; k < 6; ++k) {
    const int x = filter::kMisalignmentElements[k][0], y = filter::kMisalignmentElements[k][1];
    e(offset + k) = estimate(x, y) - truth(x, y);
  }
}

constexpr std::array<OptionalBlockTruth, 4> kOptionalBlockTruth = {{
    {"accel_scale_factor", 3,
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t, RecordVec& e, int offset) {
       e.segment<3>(offset) = f.scale_factors().s_a - (t.accel_matrix.diagonal().array() - 1.0).matrix();
     }},
    {"gyro_scale_factor", 3,
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t, RecordVec& e, int offset) {
       e.segment<3>(offset) = f.scale_factors().s_g - (t.gyro_matrix.diagonal().array() - 1.0).matrix();
     }},
    {"accel_misalignment", 6,
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t, RecordVec& e, int offset) {
       put_misalignment(f.scale_factors().m_a, t.accel_matrix, e, offset);
     }},
    {"gyro_misalignment", 6,
     [](const filter::AugmentedTcEkf& f, const ImuRunErrors& t, RecordVec& e, int offset) {
       put_misalignment(f.scale_factors().m_g, t.gyro_matrix, e, offset);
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
    if (!entry || b.size != entry->size)
      throw std::logic_error("run engine: no truth for the recorded state block '" + b.name +
                             "' (src/run/recorded_states.cpp)");
    entry->error(filter, truth, e, b.offset);
  }
}

}  // namespace navmc
