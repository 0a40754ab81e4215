// Command-line options that set configuration keys (aquavis/config.hpp). Every value goes through the
// key table, so it is parsed and range-checked exactly like the same key in a YAML file, and an error
// names the option and the key. Options given on the command line override the configuration file.
#pragma once
#include <CLI/CLI.hpp>
#include <list>
#include <string>
#include <vector>

#include "aquavis/config.hpp"

namespace aquavis::cli {

class KeyOptions {
 public:
  // FLAGS VALUE sets KEY (a list key takes comma-separated values). The help is the key's own (its spec,
  // aquavis/param_ranges.hpp) followed by the key, its range or names, and its value in `defaults`.
  CLI::Option* add(CLI::App& cmd, const std::string& flags, const std::string& key, const PipelineParams& defaults);
  // FLAGS alone sets KEY to VALUE (a switch such as --gray); the help is the key's own.
  CLI::Option* add_switch(CLI::App& cmd, const std::string& flags, const std::string& key, const std::string& value);
  // FLAGS A,B,... sets KEYS[0] = A, KEYS[1] = B, ... (`help` says what the values are together).
  CLI::Option* add_split(CLI::App& cmd, const std::string& flags, const std::vector<std::string>& keys, const std::string& help,
                         const PipelineParams& defaults);
  // Sets the keys of the options that were given, in the order they were added. Throws
  // Error(invalid_argument) "--OPTION: KEY: what is wrong".
  void apply(PipelineParams& params) const;

 private:
  struct Binding {
    CLI::Option* option = nullptr;
    std::vector<std::string> keys;
    std::string value;  // what CLI11 read (or the switch's fixed value)
    bool is_switch = false;
  };
  std::list<Binding> bindings_;  // CLI11 writes into Binding::value: the addresses must not move
};

// "--set KEY=VALUE" (repeatable): any key, for those without an option of their own.
void apply_set_options(const std::vector<std::string>& assignments, PipelineParams& params);

}  // namespace aquavis::cli
