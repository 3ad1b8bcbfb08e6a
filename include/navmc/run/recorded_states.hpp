#pragma once
/// @file
/// Which states a run records (its filter's state::Layout) and the truth of the optional blocks,
/// so that the run engine, the results writer and the campaign summary all follow one layout.

#include "navmc/filter/augmented_tc_ekf.hpp"
#include "navmc/filter/layout.hpp"
#include "navmc/imu/imu_simulator.hpp"
#include "navmc/run/run_record.hpp"
#include "navmc/run/scenario.hpp"

namespace navmc {

/// The recorded layout of a scenario's filter: Layout::inertial() for loosely coupled and
/// INS-only, AugmentedTcEkf::layout_of() for a tightly coupled filter with optional states
/// (per-satellite range errors are nuisance states: not in the layout), else
/// Layout::tightly_coupled(). Its size is at most kMaxRecordedStates, its blocks at most
/// kMaxRecordedBlocks.
state::Layout recorded_layout(const Scenario& scenario);

/// Error x_hat - x of the layout's optional blocks (offset >= state::kNx) written into e
/// (e.size() >= layout.size()), from the filter's estimates and the run's IMU truth. Each block
/// name of Layout::tightly_coupled_augmented() has one entry in recorded_states.cpp.
/// @throws std::logic_error for a block without an entry (a layout grew without its truth)
void optional_block_errors(const state::Layout& layout, const filter::AugmentedTcEkf& filter,
                           const ImuRunErrors& truth, RecordVec& e);

}  // namespace navmc
