// JSON as the commands write it (--json, --boxes, eval reports). Names come from the file system, where a
// name is any bytes: nlohmann's dump() throws on bytes that are not UTF-8 (type_error 316), after the
// whole run. Here such bytes become U+FFFD, so the file is still valid JSON; every UTF-8 name comes back
// unchanged when the file is parsed (fuzz/fuzz_json_names.cpp checks both).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace aquavis::cli {

// One line (indent -1, JSON lines) or an indented document.
std::string json_text(const nlohmann::json& value, int indent = -1);

}  // namespace aquavis::cli
