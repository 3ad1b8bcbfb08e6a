// The runtime state Layout: built from the block table, so its vocabulary is the table's.
#include "navmc/filter/layout.hpp"

#include <gtest/gtest.h>

namespace navmc::state {
namespace {

TEST(Layout, TightlyCoupledIsTheWholeTable) {
  const Layout l = Layout::tightly_coupled();
  ASSERT_EQ(l.size(), kNx);
  const std::vector<std::string> names = l.state_names(), units = l.state_units();
  ASSERT_EQ(names.size(), static_cast<std::size_t>(kNx));
  for (int i = 0; i < kNx; ++i) {
    EXPECT_EQ(names[static_cast<std::size_t>(i)], kStateNames[static_cast<std::size_t>(i)]);
    EXPECT_EQ(units[static_cast<std::size_t>(i)], kStateUnits[static_cast<std::size_t>(i)]);
  }
  EXPECT_EQ(l.block_names().size(), static_cast<std::size_t>(kBlockCount));
  EXPECT_EQ(l.block_dof(), (std::vector<std::int64_t>{3, 3, 3, 3, 3, 2}));
}

TEST(Layout, InertialDropsTheClock) {
  const Layout l = Layout::inertial();
  EXPECT_EQ(l.size(), kNxInertial);
  EXPECT_EQ(l.state_names().size(), static_cast<std::size_t>(kNxInertial));
  EXPECT_EQ(l.state_names().back(), "gyro_bias_z");
  EXPECT_EQ(l.block_names().back(), "gyro_bias");
  int next = 0;
  for (const LayoutBlock& b : l.blocks()) {
    EXPECT_EQ(b.offset, next) << b.name;
    EXPECT_EQ(b.names.size(), static_cast<std::size_t>(b.size));
    next += b.size;
  }
  EXPECT_EQ(next, l.size());
}

}  // namespace
}  // namespace navmc::state
