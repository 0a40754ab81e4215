// The command line's --set KEY=VALUE overrides (cli::apply_set_options), one per line of the input, then
// the whole-configuration check run makes after them. What they set must dump (config --dump) and read
// back to the same dump.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"
#include "key_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> assignments;
  std::stringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line);) assignments.push_back(line);
  aquavis::PipelineParams params;
  try {
    aquavis::cli::apply_set_options(assignments, params);
    aquavis::validate(params);
  } catch (const aquavis::Error&) {
    return 0;
  }
  const std::string dump = aquavis::dump_config(params);
  if (aquavis::dump_config(aquavis::parse_config(dump, "dump")) != dump) {
    std::fprintf(stderr, "--set: the dump does not read back to itself for:\n%.*s\n", int(size), reinterpret_cast<const char*>(data));
    std::abort();
  }
  return 0;
}
