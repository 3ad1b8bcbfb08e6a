#pragma once
// The scenario of `navmc lincov` and `navmc budget`: a scenario file, the built-in flight, or one
// cell of a campaign file (--cell NAME, the cell names of `navmc run`, e.g. "outage_s=60").

#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/run/scenario.hpp"

#include <string>

namespace navmc::app {

inline Scenario load_scenario_or_cell(const std::string& file, const std::string& cell) {
  if (cell.empty()) return file.empty() ? default_scenario() : parse_scenario_file(file);
  if (file.empty()) throw ConfigError("--cell needs a campaign file");
  const mc::Campaign c = mc::parse_campaign_file(file);
  std::string names;
  for (const mc::Cell& k : c.cells) {
    if (k.name == cell) return k.scenario;
    names += (names.empty() ? "" : ", ") + ("'" + k.name + "'");
  }
  throw ConfigError(file + ": no cell '" + cell + "'; the cells are " + names);
}

}  // namespace navmc::app
