#include "key_options.hpp"

#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"

namespace aquavis::cli {
namespace {

// " [KEY: RANGE; default VALUE]": the range (or names) as the dump writes it.
std::string key_note(const std::string& key, const PipelineParams& defaults) {
  return " [" + key + ": " + config_key(key).range + "; default " + config_value(defaults, key) + "]";
}

// A key's help as an option's: "Coarse search radius (px)..." goes on in the next key of the dump, which
// the option does not show.
std::string standalone(std::string help) {
  if (help.size() > 3 && help.ends_with("...")) help.replace(help.size() - 3, 3, ".");
  return help;
}

std::string first_name(const CLI::Option* option) {
  return option->get_lnames().empty() ? option->get_name() : "--" + option->get_lnames().front();
}

}  // namespace

CLI::Option* KeyOptions::add(CLI::App& cmd, const std::string& flags, const std::string& key, const PipelineParams& defaults) {
  Binding& b = bindings_.emplace_back();
  b.keys = {key};
  b.option = cmd.add_option(flags, b.value, standalone(config_key(key).help) + key_note(key, defaults));
  const auto choices = config_choices(key);
  std::string type = choices.empty() ? (param_spec(key).max_items > 0 ? "A,B,..." : "VALUE") : "";
  for (const auto& c : choices) type += (type.empty() ? "" : "|") + c;
  b.option->type_name(type);
  return b.option;
}

CLI::Option* KeyOptions::add_switch(CLI::App& cmd, const std::string& flags, const std::string& key, const std::string& value) {
  Binding& b = bindings_.emplace_back();
  b.keys = {key};
  b.value = value;
  b.is_switch = true;
  const std::string description = standalone(config_key(key).help) + " [" + key + ": " + value + "]";
  b.option = cmd.add_flag(flags, description);
  return b.option;
}

CLI::Option* KeyOptions::add_split(CLI::App& cmd, const std::string& flags, const std::vector<std::string>& keys,
                                   const std::string& help, const PipelineParams& defaults) {
  Binding& b = bindings_.emplace_back();
  b.keys = keys;
  std::string note = " [";
  for (std::size_t i = 0; i < keys.size(); ++i) note += (i ? ", " : "") + keys[i] + ": " + config_key(keys[i]).range;
  note += "; default ";
  for (std::size_t i = 0; i < keys.size(); ++i) note += (i ? "," : "") + config_value(defaults, keys[i]);
  b.option = cmd.add_option(flags, b.value, help + note + "]");
  b.option->type_name("A,B");
  return b.option;
}

void KeyOptions::apply(PipelineParams& params) const {
  for (const auto& b : bindings_) {
    if (b.option->count() == 0) continue;
    const std::string origin = first_name(b.option);
    if (b.keys.size() == 1) {
      set_config_value(params, b.keys[0], b.value, origin);
      continue;
    }
    std::vector<std::string> parts;
    std::stringstream in(b.value);
    for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
    if (parts.size() != b.keys.size())
      throw Error(ErrorKind::invalid_argument, origin + ": takes " + std::to_string(b.keys.size()) + " comma-separated values, got '" +
                                                   b.value + "'");
    for (std::size_t i = 0; i < parts.size(); ++i) set_config_value(params, b.keys[i], parts[i], origin);
  }
}

void apply_set_options(const std::vector<std::string>& assignments, PipelineParams& params) {
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(ErrorKind::invalid_argument, "--set: expected KEY=VALUE (e.g. track.kalman.model=ca), got '" + a + "'");
    set_config_value(params, a.substr(0, eq), a.substr(eq + 1), "--set " + a);
  }
}

}  // namespace aquavis::cli
