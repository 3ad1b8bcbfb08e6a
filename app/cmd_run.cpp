// Placeholder registration, replaced by the owner of this subcommand in this session.
#include "commands.hpp"

namespace navmc::app {

void add_run_command(CLI::App& app, CommandAction& action) {
  CLI::App* sub = app.add_subcommand("run", "(being written)");
  sub->callback([&action] { action = [] { return 1; }; });
}

}  // namespace navmc::app
