// Reports of a bench run: aligned text table, JSON, markdown. Each shows the machine and the rows.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <ostream>

#include "aquavis/bench/bench.hpp"

namespace aquavis::bench {
namespace {

std::string ms(double v) {
  if (v < 10) return fmt::format("{:.3f}", v);
  if (v < 100) return fmt::format("{:.2f}", v);
  return fmt::format("{:.1f}", v);
}
std::string ratio(double v) { return v > 0 ? fmt::format("{:.2f}", v) : std::string("-"); }
std::string optional_ms(const std::optional<double>& v) { return v ? ms(*v) : std::string("-"); }
std::string size(const BenchRow& r) {
  return r.variant.empty() ? fmt::format("{}x{}", r.width, r.height) : fmt::format("{}x{} {}", r.width, r.height, r.variant);
}
std::string gib(std::uint64_t bytes) { return fmt::format("{:.1f} GiB", double(bytes) / double(1ULL << 30)); }
std::string device_cell(const BenchRow& r) { return r.software ? r.device + " (software)" : r.device; }

std::vector<std::string> machine_lines(const MachineInfo& m) {
  std::vector<std::string> lines{
      fmt::format("cpu: {} ({} cores), memory {}", m.cpu_model, m.cores, gib(m.memory_bytes)),
      fmt::format("os: {}", m.os),
      fmt::format("build: {}, OpenCV {}, aquavis {}", m.compiler, m.opencv_version, m.aquavis_commit),
  };
  for (const auto& d : m.devices) lines.push_back("device: " + describe(d));
  if (m.devices.empty()) lines.emplace_back("device: none found");
  return lines;
}

constexpr std::size_t kColumns = 10;
using Cells = std::array<std::string, kColumns>;
constexpr Cells kHeader{"stage", "impl", "device", "input", "median ms", "p95 ms", "fps", "x anchor", "device ms", "setup ms"};
constexpr std::array<bool, kColumns> kRightAligned{false, false, false, true, true, true, true, true, true, true};

Cells cells(const BenchRow& r) {
  return {r.stage, r.impl, device_cell(r), size(r), ms(r.median_ms), ms(r.p95_ms), fmt::format("{:.1f}", r.fps),
          ratio(r.ratio_to_anchor), optional_ms(r.device_ms), ms(r.setup_ms)};
}

std::string markdown_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

nlohmann::json device_json(const DeviceInfo& d) {
  return {{"backend", std::string(to_string(d.backend))},
          {"index", d.index},
          {"name", d.name},
          {"vendor", d.vendor},
          {"driver", d.driver},
          {"api_version", d.api_version},
          {"software", d.software},
          {"gpu", d.gpu},
          {"memory_bytes", d.memory_bytes},
          {"max_allocation_bytes", d.max_allocation_bytes},
          {"max_workgroup_size", d.max_workgroup_size},
          {"compute_units", d.compute_units},
          {"subgroup_size", d.subgroup_size},
          {"timestamp_period_ns", d.timestamp_period_ns}};
}

}  // namespace

void print_table(std::ostream& out, const MachineInfo& machine, const std::vector<BenchRow>& rows) {
  for (const auto& line : machine_lines(machine)) out << line << '\n';
  out << '\n';
  std::vector<Cells> table{kHeader};
  for (const auto& r : rows) table.push_back(cells(r));
  std::array<std::size_t, kColumns> width{};
  for (const auto& row : table)
    for (std::size_t c = 0; c < kColumns; ++c) width[c] = std::max(width[c], row[c].size());
  for (const auto& row : table) {
    std::string line;
    for (std::size_t c = 0; c < kColumns; ++c) {
      if (c) line += "  ";
      line += kRightAligned[c] ? fmt::format("{:>{}}", row[c], width[c]) : fmt::format("{:<{}}", row[c], width[c]);
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out << line << '\n';
  }
  if (rows.empty()) out << "(no results)\n";
}

nlohmann::json to_json(const MachineInfo& m, const std::vector<BenchRow>& rows) {
  nlohmann::json devices = nlohmann::json::array();
  for (const auto& d : m.devices) devices.push_back(device_json(d));
  nlohmann::json results = nlohmann::json::array();
  for (const auto& r : rows)
    results.push_back({{"stage", r.stage},
                       {"impl", r.impl},
                       {"variant", r.variant},
                       {"device", r.device},
                       {"software", r.software},
                       {"width", r.width},
                       {"height", r.height},
                       {"frames", r.frames},
                       {"median_ms", r.median_ms},
                       {"p95_ms", r.p95_ms},
                       {"fps", r.fps},
                       {"ratio_to_anchor", r.ratio_to_anchor},
                       {"device_ms", r.device_ms ? nlohmann::json(*r.device_ms) : nlohmann::json(nullptr)},
                       {"setup_ms", r.setup_ms}});
  return {{"machine",
           {{"cpu_model", m.cpu_model},
            {"cores", m.cores},
            {"memory_bytes", m.memory_bytes},
            {"os", m.os},
            {"compiler", m.compiler},
            {"opencv_version", m.opencv_version},
            {"aquavis_commit", m.aquavis_commit},
            {"devices", devices}}},
          {"results", results}};
}

std::string to_markdown(const MachineInfo& machine, const std::vector<BenchRow>& rows) {
  std::string md;
  for (const auto& line : machine_lines(machine)) md += "- " + markdown_escape(line) + "\n";
  md += "\n| stage | impl | device | input | frames | median ms | p95 ms | fps | x anchor | device ms | setup ms |\n";
  md += "|---|---|---|---|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const auto& r : rows)
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.1f} | {} | {} | {} |\n", r.stage, r.impl,
                      markdown_escape(device_cell(r)), size(r), r.frames, ms(r.median_ms), ms(r.p95_ms), r.fps,
                      ratio(r.ratio_to_anchor), optional_ms(r.device_ms), ms(r.setup_ms));
  return md;
}

}  // namespace aquavis::bench
