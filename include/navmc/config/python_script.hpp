#pragma once
/// @file
/// Running the project's Python plotting scripts (analysis/plots/*.py) from `navmc analyze` and
/// `navmc characterize`: one interpreter search and one way of quoting arguments for both.

#include <string>
#include <vector>

namespace navmc {

/// Interpreters tried, in order: `wanted` (e.g. a --python option) if not empty, the
/// NAVMC_PYTHON environment variable if set, `python3` on PATH, then /usr/bin/python3 (where
/// Debian's python3-matplotlib lives even when PATH starts with another interpreter, e.g. a
/// virtual environment without matplotlib).
std::vector<std::string> python_candidates(const std::string& wanted);

/// The first candidate that can import every module in `modules` (e.g. {"matplotlib",
/// "numpy"}); "" if none, with `why_not` listing what each candidate said.
std::string find_python(const std::string& wanted, const std::vector<std::string>& modules,
                        std::string& why_not);

/// Run `python args...` through /bin/sh with every word single-quoted (any character is safe),
/// stdout and stderr captured into `output`. Returns the exit status, or -1 if the interpreter
/// could not be started or was killed by a signal.
int run_python(const std::string& python, const std::vector<std::string>& args, std::string& output);

/// Where one of the project's plotting scripts (`name`, e.g. "navmc_plots.py") is, tried in order:
/// `given` if not empty (returned even if missing, so the caller's message names it), the
/// environment variable `env_var` (if not null and set), `$NAVMC_SOURCE_DIR/analysis/plots/`,
/// `<prefix>/share/navmc/plots/` of an installed executable (`<prefix>/bin/navmc`),
/// `analysis/plots/` in the executable's directory or up to four directories above it (a build
/// tree inside the source tree), `analysis/plots/` below the current directory, and
/// `source_tree_dir` (the source tree the executable was built from; may be empty). Returns ""
/// when none exists; `tried` lists the places looked at, for the caller's message.
std::string find_plot_script(const std::string& name, const std::string& given, const char* env_var,
                             const std::string& source_tree_dir, std::string& tried);

}  // namespace navmc
