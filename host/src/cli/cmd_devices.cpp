// aquavis devices: every device of every backend, and what went wrong with a backend that has none.
#include <iostream>

#include "cli_common.hpp"

namespace aquavis::cli {

void add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "list every compute device found: backend, name, hardware or software, limits");
  cmd->callback([] {
    std::vector<std::string> problems;
    const auto devices = enumerate_devices(&problems, aquavis::DeviceOptions::from_environment());
    for (const auto& d : devices) std::cout << describe(d) << "\n";
    for (const auto& p : problems) std::cout << "(" << p << ")\n";
  });
}

}  // namespace aquavis::cli
