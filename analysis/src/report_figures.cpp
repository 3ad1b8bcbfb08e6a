// Figures: analysis/plots/navmc_plots.py reads the campaign file and summary.json and prints one
// "figure: NAME" line per PNG it writes.
#include "report_parts.hpp"

#include "navmc/config/python_script.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace navmc::analysis::detail {

void make_figures(ReportContext& ctx, const std::string& json_path) {
  ReportResult& res = ctx.result;
  if (!ctx.ro.plots) {
    res.figure_message = "figures not requested (--no-plots)";
    return;
  }
  std::string why;
  const std::string py = find_python(ctx.ro.python, {"matplotlib", "h5py", "numpy"}, why);
  std::string tried;
  const std::string script =
      find_plot_script("navmc_plots.py", ctx.ro.plots_script, "NAVMC_PLOTS", NAVMC_SOURCE_TREE, tried);
  if (py.empty()) {
    res.figure_message = "figures not made: no Python 3 with matplotlib, h5py and numpy found (" + why +
                         "set NAVMC_PYTHON or --python, or install python3-matplotlib python3-h5py python3-numpy)";
    return;
  }
  if (script.empty() || !std::filesystem::exists(script)) {
    res.figure_message = "figures not made: plotting script " + (script.empty() ? "navmc_plots.py" : script) +
                         " not found" + (tried.empty() ? "" : " (looked in " + tried + ")") +
                         "; set NAVMC_PLOTS";
    return;
  }
  const std::string dir = (std::filesystem::path(ctx.ro.out_dir) / "figures").string();
  std::string log;
  std::vector<std::string> args = {script, ctx.file.path(), json_path, dir, "--cell", ctx.plot_cell, "--run",
                                   std::to_string(ctx.ro.plot_run)};
  if (ctx.opt.from_s) args.insert(args.end(), {"--from-s", fmt::format("{:.17g}", *ctx.opt.from_s)});
  const int rc = run_python(py, args, log);
  if (rc != 0) {
    res.figure_message = fmt::format("figures not made: {} exited with {}: {}", script, rc, log);
    return;
  }
  res.figures = true;
  std::istringstream ls(log);
  std::string line;
  while (std::getline(ls, line))
    if (line.rfind("figure: ", 0) == 0) res.figure_files.push_back("figures/" + line.substr(8));
  res.figure_message = fmt::format("{} figures in {}", res.figure_files.size(), dir);
}

}  // namespace navmc::analysis::detail
