// The pipeline's configuration as YAML: one key for every parameter of every stage (enhance, detect,
// wake, track, guidance), each with its default, range and meaning; `aquavis config --dump` prints them.
// Every key is optional: a file sets the keys it names over a base (the defaults), the rest keep theirs.
// One table in config.cpp holds the keys; the YAML files, the dump and the command line all go through it.
// Their ranges and help come from aquavis/param_ranges.hpp, the same ranges that validate() checks.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/pipeline.hpp"

namespace aquavis {

struct ConfigKeyInfo {
  std::string path;   // "track.kalman.process_noise"
  std::string range;  // "> 0", "[3, 5]", "gmm | gbm", "true | false"
  std::string help;   // meaning and units
};

// Every key, in the order of the dump.
std::vector<ConfigKeyInfo> config_keys();
// One key; throws Error(invalid_argument) for an unknown key.
ConfigKeyInfo config_key(std::string_view key);

// The largest configuration (or stereo rig) file aquavis reads: checked before parsing, because the YAML
// parser needs ~80 times a file's size in memory (a 50 MB list took 3.9 GB and 21 s to reject). The
// dump of every key is under 20 KiB.
inline constexpr std::uintmax_t kMaxConfigFileBytes = 1u << 20;

// Reads a YAML file over `base` and validates the result as a whole (validate(PipelineParams)).
// Throws Error(io) when the file cannot be read or is over kMaxConfigFileBytes, and Error(invalid_argument) "FILE:LINE: KEY: what is
// wrong" for a YAML syntax error, an unknown key, a value of the wrong type or outside its range.
// (Overloads rather than default arguments: GCC 12 warns falsely about a defaulted PipelineParams temporary.)
PipelineParams load_config(const std::filesystem::path& file, const PipelineParams& base);
PipelineParams load_config(const std::filesystem::path& file);  // over the defaults
// The same from YAML text; `origin` names it in the errors.
PipelineParams parse_config(std::string_view yaml, std::string_view origin, const PipelineParams& base);
PipelineParams parse_config(std::string_view yaml, std::string_view origin);

// Every key with a comment above it (meaning, units, range): parse_config of it gives back `params` exactly.
std::string dump_config(const PipelineParams& params);
std::string dump_config();  // the defaults

// Sets one key from text as a command line gives it: a scalar as written ("0.02", "cv", "true", "ed"),
// a list comma-separated ("5,24,48"). Throws Error(invalid_argument) "ORIGIN: KEY: what is wrong";
// the result is not validated as a whole (call validate() once every key is set).
void set_config_value(PipelineParams& params, std::string_view key, std::string_view value, std::string_view origin);
// One key's value as the dump writes it; throws Error(invalid_argument) for an unknown key.
std::string config_value(const PipelineParams& params, std::string_view key);
// The names a key of named values takes ("fct" for track.tracker), in table order; empty for other keys.
std::vector<std::string> config_choices(std::string_view key);

}  // namespace aquavis
