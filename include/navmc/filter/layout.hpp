#pragma once
/// @file
/// The runtime description of a filter's recorded error state: its blocks (name, offset, size,
/// NEES dof, per-state names and SI units), built from the block table of state_layout.hpp.
/// Everything that describes a cell's states (the results file's per-cell `state_names`,
/// `state_units`, `nees_blocks`, `nees_block_dof`, the run engine's state count) follows the
/// cell's Layout instead of restating 17 or 15.

#include "navmc/filter/state_layout.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace navmc::state {

/// One block of a Layout (a runtime copy of a StateBlock, so layouts with blocks beyond the
/// compile-time table can be described the same way).
struct LayoutBlock {
  std::string name;                ///< block name, as stored in results files
  int offset = 0;                  ///< first state index
  int size = 0;                    ///< number of states
  int nees_dof = 0;                ///< chi-square dof of the block NEES
  std::vector<std::string> names;  ///< per-state names (size entries)
  std::vector<std::string> units;  ///< per-state SI units (size entries)
};

class Layout {
 public:
  /// The tightly coupled filter's 17 states (kStateBlocks, clock included).
  static Layout tightly_coupled() { return from_table(kBlockCount); }
  /// The loosely coupled / INS-only 15 states (kStateBlocks without the clock).
  static Layout inertial() { return from_table(kBlockCount - 1); }
  /// The augmented tightly coupled filter's recorded states (augmented_tc_ekf.hpp): the 17
  /// states, then the optional blocks switched on, in this order (offsets follow):
  ///   accel_scale_factor (3, "-"): ds_a = s_hat_a - s_a, body x, y, z
  ///   gyro_scale_factor  (3, "-"): ds_g = s_hat_g - s_g, body x, y, z
  ///   accel_misalignment (6, "rad"): dm_a = m_hat_a - m_a, elements xy, xz, yx, yz, zx, zy of M_a
  ///   gyro_misalignment  (6, "rad"): dm_g = m_hat_g - m_g, likewise
  /// (M: measured = (I + S + M) true; element xy, state `<block>_xy`, couples the true axis y
  /// into the measured axis x.)
  static Layout tightly_coupled_augmented(bool accel_scale_factor, bool gyro_scale_factor,
                                          bool accel_misalignment = false, bool gyro_misalignment = false) {
    Layout l = tightly_coupled();
    if (accel_scale_factor) l.append_axes("accel_scale_factor", "-");
    if (gyro_scale_factor) l.append_axes("gyro_scale_factor", "-");
    if (accel_misalignment) l.append_off_diagonal("accel_misalignment", "rad");
    if (gyro_misalignment) l.append_off_diagonal("gyro_misalignment", "rad");
    return l;
  }

  /// Offset of the block `name`, or -1 if the layout has no such block.
  int offset_of(const std::string& name) const {
    for (const LayoutBlock& b : blocks_)
      if (b.name == name) return b.offset;
    return -1;
  }

  int size() const { return n_; }
  const std::vector<LayoutBlock>& blocks() const { return blocks_; }

  std::vector<std::string> state_names() const { return per_state(&LayoutBlock::names); }
  std::vector<std::string> state_units() const { return per_state(&LayoutBlock::units); }
  std::vector<std::string> block_names() const {
    std::vector<std::string> out;
    for (const LayoutBlock& b : blocks_) out.push_back(b.name);
    return out;
  }
  std::vector<std::int64_t> block_dof() const {
    std::vector<std::int64_t> out;
    for (const LayoutBlock& b : blocks_) out.push_back(b.nees_dof);
    return out;
  }

 private:
  static Layout from_table(int n_blocks) {
    Layout l;
    for (int i = 0; i < n_blocks; ++i) {
      const StateBlock& t = kStateBlocks[static_cast<std::size_t>(i)];
      LayoutBlock b{t.name, t.offset, t.size, t.nees_dof, {}, {}};
      for (int j = 0; j < t.size; ++j) {
        b.names.emplace_back(t.names[static_cast<std::size_t>(j)]);
        b.units.emplace_back(t.units[static_cast<std::size_t>(j)]);
      }
      l.n_ = t.offset + t.size;
      l.blocks_.push_back(std::move(b));
    }
    return l;
  }
  // A three-state body-axis block named `name` with states name_x, name_y, name_z.
  void append_axes(const std::string& name, const std::string& unit) {
    LayoutBlock b{name, n_, 3, 3, {name + "_x", name + "_y", name + "_z"}, {unit, unit, unit}};
    n_ += 3;
    blocks_.push_back(std::move(b));
  }
  // A six-state block of the off-diagonal elements of a body-axis matrix: name_xy, name_xz,
  // name_yx, name_yz, name_zx, name_zy (row axis first).
  void append_off_diagonal(const std::string& name, const std::string& unit) {
    LayoutBlock b{name, n_, 6, 6, {}, {}};
    for (const char* e : {"xy", "xz", "yx", "yz", "zx", "zy"}) {
      b.names.push_back(name + "_" + e);
      b.units.push_back(unit);
    }
    n_ += 6;
    blocks_.push_back(std::move(b));
  }
  std::vector<std::string> per_state(std::vector<std::string> LayoutBlock::*field) const {
    std::vector<std::string> out;
    for (const LayoutBlock& b : blocks_) out.insert(out.end(), (b.*field).begin(), (b.*field).end());
    return out;
  }

  int n_ = 0;
  std::vector<LayoutBlock> blocks_;
};

}  // namespace navmc::state
