#pragma once
// A small matched campaign with an early transient, for the analysis-window tests:
// ci-consistency.toml (matched-model) with 30 runs, one cell, the 15 s outage at 90 s, and the
// filter started 60/-60/40 m (N/E/D) off while its P0 says 3 m. The first update leaves a residual
// the filter does not believe (position NEES ~90 per 3 dof at t = 0, ANEES ~100 for n = 17), which
// GPS removes over ~15 s; from about 20 s on the cell is consistent.

#include <gtest/gtest.h>

#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc::test {

/// DIR/transient-STORE.h5, written on the first call (store = "full" or "summary").
inline std::string transient_campaign_file(const std::filesystem::path& dir, const std::string& store) {
  const std::string path = (dir / ("transient-" + store + ".h5")).string();
  if (std::filesystem::exists(path)) return path;
  const std::string campaigns = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns";
  std::ifstream in(campaigns + "/ci-consistency.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"runs = 100", "runs = 30"},
                                 {"store = \"full\"", "store = \"" + store + "\""},
                                 {"r_scale = [1.0, 0.5]", "r_scale = [1.0]"}}) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  text += "\n[scenario.filter.initial_error]\nposition_ned_m = [60.0, -60.0, 40.0]\n";
  const mc::Campaign c = mc::parse_campaign_string(text, campaigns + "/ci-consistency.toml", campaigns);
  mc::RunOptions o;
  o.output_path = path;
  o.force = true;
  o.threads = 2;
  EXPECT_TRUE(mc::run_campaign(c, o).complete);
  return path;
}

}  // namespace navmc::test
