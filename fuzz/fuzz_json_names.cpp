// The JSON writers with odd names: a sequence (a folder's name: any bytes but '/' and NUL on Linux) in
// eval detect's report (cli::to_json) written as the commands write JSON (cli::json_text, indented and as
// a JSON line). What is written must parse back with nlohmann_json, and a UTF-8 name must come back
// unchanged (bytes that are not UTF-8 are written as U+FFFD).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "detection_report.hpp"
#include "json_text.hpp"

namespace {

bool is_utf8(const std::string& s) {
  try {
    (void)nlohmann::json(s).dump();  // strict: throws type_error 316 on invalid UTF-8
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

void check_round_trip(const std::string& text, const std::string& name, bool utf8) {
  const nlohmann::json back = nlohmann::json::parse(text);  // throws (a crash here) on invalid JSON
  const auto& seq = back.at("sequences").at(0);
  if (utf8 && (seq.at("name").get<std::string>() != name || seq.at("category").get<std::string>() != name ||
               !back.at("methods").at(0).is_string() || back.at("methods").at(0).get<std::string>() != name)) {
    std::fprintf(stderr, "a UTF-8 name did not come back unchanged\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name(reinterpret_cast<const char*>(data), size);
  aquavis::cli::DetectionReport report;
  report.methods = {name};
  report.setup = name;
  aquavis::cli::SequenceScores s;
  s.name = name;
  s.category = name;
  s.frames = 3;
  s.methods.resize(1);
  report.sequences.push_back(s);
  const nlohmann::json j = aquavis::cli::to_json(report);
  const bool utf8 = is_utf8(name);
  check_round_trip(aquavis::cli::json_text(j, 2), name, utf8);
  check_round_trip(aquavis::cli::json_text(j), name, utf8);
  return 0;
}
