// Placeholder registration, replaced by the owner of this subcommand in this session.
#include "commands.hpp"

namespace navmc::app {

void add_export_rinex_command(CLI::App& app, CommandAction& action) {
  CLI::App* sub = app.add_subcommand("export-rinex", "(being written)");
  sub->callback([&action] { action = [] { return 1; }; });
}

}  // namespace navmc::app
