// aquavis config --dump | --check FILE: the configuration file of `run` (aquavis/config.hpp).
#include <iostream>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"
#include "cli_common.hpp"

namespace aquavis::cli {
namespace {

struct ConfigCommand {
  bool dump = false;
  std::string check;

  void run() const {
    if (!dump && check.empty())
      throw Error(ErrorKind::invalid_argument, "config: give --dump, or --check FILE (both: the file's full configuration)");
    if (check.empty()) {
      std::cout << dump_config();
      return;
    }
    const PipelineParams params = load_config(check);
    if (dump)
      std::cout << dump_config(params);
    else
      std::cout << check << ": ok\n";
  }
};

}  // namespace

void add_config_command(CLI::App& app) {
  auto state = std::make_shared<ConfigCommand>();
  auto* cmd = app.add_subcommand("config", "the configuration file of `run`: print every key with its default, or check a file");
  cmd->add_flag("--dump", state->dump, "print the full configuration as YAML, a comment per key (meaning, units, range)");
  cmd->add_option("--check", state->check, "read FILE.yaml: exit 0 when valid, else name the key that is wrong");
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
