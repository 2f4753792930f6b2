#include <iostream>

#include "commands.hpp"

namespace recal::cli {

Command add_version_command(CLI::App& parent) {
  Command command;
  command.app = parent.add_subcommand("version", "Print the recal version");
  command.run = [] {
    std::cout << "recal 0.1.0\n";
    return kExitSuccess;
  };
  return command;
}

}  // namespace recal::cli
