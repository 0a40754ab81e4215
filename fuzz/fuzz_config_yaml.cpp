// The YAML configuration reader (aquavis run --config FILE): parse_config, the buffer entry point of
// load_config. Any YAML must either give parameters or throw aquavis::Error. Every key the input
// changed must round-trip: its value as config --dump writes it, read back over the result, is the same
// value. (Key by key rather than the whole 14 KiB dump: ~50 times faster, and the dump of unchanged keys
// is config_test's.)
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"

namespace {

// "track.kalman.model" = V as nested YAML maps.
std::string yaml_of(const std::string& key, const std::string& value) {
  std::string out, indent;
  std::size_t from = 0;
  for (std::size_t dot; (dot = key.find('.', from)) != std::string::npos; from = dot + 1, indent += "  ")
    out += indent + key.substr(from, dot - from) + ":\n";
  return out + indent + key.substr(from) + ": " + value + "\n";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view yaml(reinterpret_cast<const char*>(data), size);
  aquavis::PipelineParams params;
  try {
    params = aquavis::parse_config(yaml, "fuzz.yaml");
  } catch (const aquavis::Error&) {
    return 0;  // rejected with aquavis's own error: what the CLI reports
  }
  static const aquavis::PipelineParams defaults;
  static const auto keys = aquavis::config_keys();
  for (const auto& k : keys) {
    const std::string value = aquavis::config_value(params, k.path);
    if (value == aquavis::config_value(defaults, k.path)) continue;
    const aquavis::PipelineParams back = aquavis::parse_config(yaml_of(k.path, value), "round trip", params);
    if (aquavis::config_value(back, k.path) != value) {
      std::fprintf(stderr, "%s: '%s' reads back as '%s'\n", k.path.c_str(), value.c_str(), aquavis::config_value(back, k.path).c_str());
      std::abort();
    }
  }
  return 0;
}
