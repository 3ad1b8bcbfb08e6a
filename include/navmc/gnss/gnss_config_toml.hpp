#pragma once
/// @file
/// Reads a GnssConfig from the `[gnss]` TOML table (keys and units listed in gnss_config.hpp).
/// Unknown keys and bad values throw navmc::ConfigError naming file, line and key.

#include "navmc/config/toml_table.hpp"
#include "navmc/gnss/gnss_config.hpp"

namespace navmc {

/// @param table the `[gnss]` table; finish() is called on it and on its sub-tables.
/// Relative `almanac_file` paths are kept as written (the caller resolves them).
GnssConfig gnss_config_from_toml(const TomlTable& table);

}  // namespace navmc
