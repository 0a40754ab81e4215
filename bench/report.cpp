// Reports of a bench run: aligned text tables, JSON, markdown. Each shows the machine, the settings, the
// rows, the setup probes and the targets.
#include <fmt/format.h>

#include <algorithm>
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
std::string fps(double v) { return v < 100 ? fmt::format("{:.1f}", v) : fmt::format("{:.0f}", v); }
std::string input(int w, int h, const std::string& variant) {
  return variant.empty() ? fmt::format("{}x{}", w, h) : fmt::format("{}x{} {}", w, h, variant);
}
std::string gib(std::uint64_t bytes) { return fmt::format("{:.1f} GiB", double(bytes) / double(1ULL << 30)); }
std::string device_cell(const std::string& device, bool software) { return software ? device + " (software)" : device; }
std::string met_cell(const std::optional<bool>& met) { return !met ? "not measured" : *met ? "met" : "NOT MET"; }

std::vector<std::string> machine_lines(const MachineInfo& m) {
  std::vector<std::string> lines{
      fmt::format("cpu: {} ({} cores), memory {}", m.cpu_model, m.cores, gib(m.memory_bytes)),
      fmt::format("os: {} (kernel {})", m.os, m.kernel),
      fmt::format("build: {}, OpenCV {}, aquavis {}", m.compiler, m.opencv_version, m.aquavis_commit),
  };
  for (const auto& d : m.devices) lines.push_back("device: " + describe(d));
  if (m.devices.empty()) lines.emplace_back("device: none found");
  std::string env;
  for (const auto& [name, value] : m.environment) env += (env.empty() ? "" : " ") + name + "=" + value;
  lines.push_back("environment: " + (env.empty() ? std::string("(none of OMP_*, OPENCV_*, POCL_*, VK_*, ... set)") : env));
  return lines;
}

std::string load_line(const MachineInfo& m, const BenchResults& r) {
  auto load = [](double v) { return v < 0 ? std::string("unknown") : fmt::format("{:.2f}", v); };
  std::string line = fmt::format("load (1-min average): {} at the start, {} at the end, on {} cores", load(r.load_at_start),
                                 load(r.load_at_end), m.cores);
  if (std::max(r.load_at_start, r.load_at_end) > 0.5 * m.cores)
    line += " -- other work was running: expect noisy rows, the CPU-heavy ones most";
  return line;
}

std::string settings_line(const BenchOptions& o) {
  return fmt::format(
      "timing: per row >= {} frames and >= {} s of timed frames (at most {}), after the setup frame and up to {} "
      "warm-up frames; median/p95/p99 of wall ms per frame; device/upload/download ms from device timestamps",
      o.min_frames, o.min_seconds, o.max_frames, o.warmup_frames);
}
const char* kSetupNote =
    "setup: creation + first frame; cold = empty caches (aquavis's and the driver's, in a child process), "
    "warm = a second process on the caches the cold one filled; open = opening the device";

// A table of left-aligned text and right-aligned numbers, columns padded to their widest cell.
class TextTable {
 public:
  TextTable(std::vector<std::string> header, std::vector<bool> right) : right_(std::move(right)) {
    rows_.push_back(std::move(header));
  }
  void add(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  void print(std::ostream& out) const {
    std::vector<std::size_t> width(right_.size(), 0);
    for (const auto& row : rows_)
      for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
    for (const auto& row : rows_) {
      std::string line;
      for (std::size_t c = 0; c < row.size(); ++c) {
        if (c) line += "  ";
        line += right_[c] ? fmt::format("{:>{}}", row[c], width[c]) : fmt::format("{:<{}}", row[c], width[c]);
      }
      line.erase(line.find_last_not_of(' ') + 1);
      out << line << '\n';
    }
  }
  std::string markdown() const {
    auto escape = [](const std::string& s) {
      std::string e;
      for (char ch : s) {
        if (ch == '|') e += '\\';
        e += ch;
      }
      return e;
    };
    std::string md;
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      md += "|";
      for (const auto& cell : rows_[r]) {
        md += ' ';
        md += escape(cell);
        md += " |";
      }
      md += "\n";
      if (r == 0) {
        md += "|";
        for (bool right : right_) md += right ? "--:|" : "---|";
        md += "\n";
      }
    }
    return md;
  }

 private:
  std::vector<bool> right_;
  std::vector<std::vector<std::string>> rows_;
};

TextTable rows_table(const std::vector<BenchRow>& rows, bool full_device_names) {
  TextTable t({"stage", "impl", "device", "input", "frames", "median ms", "p95 ms", "p99 ms", "fps", "x anchor",
               "device ms", "upload ms", "download ms", "setup ms"},
              {false, false, false, true, true, true, true, true, true, true, true, true, true, true});
  for (const auto& r : rows) {
    std::string device = r.device;
    // The text table keeps to a terminal's width; JSON and markdown have the full names.
    if (!full_device_names && device.size() > 34) device = device.substr(0, 31) + "...";
    t.add({r.stage, r.impl, device_cell(device, r.software), input(r.width, r.height, r.variant),
           std::to_string(r.frames), ms(r.median_ms), ms(r.p95_ms), ms(r.p99_ms), fps(r.fps), ratio(r.ratio_to_anchor),
           optional_ms(r.device_ms), optional_ms(r.upload_ms), optional_ms(r.download_ms), ms(r.setup_ms)});
  }
  return t;
}

TextTable setup_table(const std::vector<SetupRow>& setups) {
  TextTable t({"stage", "impl", "device", "input", "cold setup ms", "warm setup ms", "cold open ms", "warm open ms", "note"},
              {false, false, false, true, true, true, true, true, false});
  for (const auto& s : setups)
    t.add({s.stage, s.impl, device_cell(s.device, s.software), input(s.width, s.height, s.variant), ms(s.cold_setup_ms),
           ms(s.warm_setup_ms), ms(s.cold_open_ms), ms(s.warm_open_ms), s.error});
  return t;
}

TextTable targets_table(const std::vector<TargetCheck>& checks) {
  TextTable t({"issue", "target", "measured", "result"}, {false, false, false, false});
  for (const auto& c : checks) t.add({c.issue, c.target, c.measured, met_cell(c.met)});
  return t;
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

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

}  // namespace

void print_table(std::ostream& out, const MachineInfo& machine, const BenchResults& results, const BenchOptions& options) {
  for (const auto& line : machine_lines(machine)) out << line << '\n';
  out << load_line(machine, results) << '\n' << settings_line(options) << "\n\n";
  if (results.rows.empty()) out << "(no results)\n";
  else rows_table(results.rows, false).print(out);
  if (!results.setups.empty()) {
    out << '\n' << kSetupNote << "\n\n";
    setup_table(results.setups).print(out);
  }
  out << "\ntargets (software devices show API overhead, not GPU speed):\n\n";
  targets_table(check_targets(results.rows)).print(out);
}

nlohmann::json to_json(const MachineInfo& m, const BenchResults& results, const BenchOptions& o) {
  nlohmann::json devices = nlohmann::json::array();
  for (const auto& d : m.devices) devices.push_back(device_json(d));
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : results.rows) {
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& s : r.steps) steps.push_back({{"name", s.name}, {"median_ms", s.median_ms}});
    rows.push_back({{"stage", r.stage},
                    {"impl", r.impl},
                    {"variant", r.variant},
                    {"device", r.device},
                    {"software", r.software},
                    {"width", r.width},
                    {"height", r.height},
                    {"frames", r.frames},
                    {"warmup_frames", r.warmup_frames},
                    {"median_ms", r.median_ms},
                    {"p95_ms", r.p95_ms},
                    {"p99_ms", r.p99_ms},
                    {"fps", r.fps},
                    {"ratio_to_anchor", r.ratio_to_anchor},
                    {"device_ms", optional_json(r.device_ms)},
                    {"upload_ms", optional_json(r.upload_ms)},
                    {"download_ms", optional_json(r.download_ms)},
                    {"steps", steps},
                    {"setup_ms", r.setup_ms}});
  }
  nlohmann::json setups = nlohmann::json::array();
  for (const auto& s : results.setups)
    setups.push_back({{"stage", s.stage},
                      {"variant", s.variant},
                      {"impl", s.impl},
                      {"device", s.device},
                      {"software", s.software},
                      {"width", s.width},
                      {"height", s.height},
                      {"cold", {{"open_ms", s.cold_open_ms}, {"setup_ms", s.cold_setup_ms}}},
                      {"warm", {{"open_ms", s.warm_open_ms}, {"setup_ms", s.warm_setup_ms}}},
                      {"error", s.error}});
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& c : check_targets(results.rows))
    targets.push_back({{"issue", c.issue},
                       {"target", c.target},
                       {"measured", c.measured},
                       {"met", c.met ? nlohmann::json(*c.met) : nlohmann::json(nullptr)}});
  nlohmann::json environment = nlohmann::json::object();
  for (const auto& [name, value] : m.environment) environment[name] = value;
  nlohmann::json sizes = nlohmann::json::array();
  for (const auto& [w, h] : o.sizes) sizes.push_back(fmt::format("{}x{}", w, h));
  return {{"machine",
           {{"cpu_model", m.cpu_model},
            {"cores", m.cores},
            {"memory_bytes", m.memory_bytes},
            {"os", m.os},
            {"kernel", m.kernel},
            {"compiler", m.compiler},
            {"opencv_version", m.opencv_version},
            {"aquavis_commit", m.aquavis_commit},
            {"environment", environment},
            {"devices", devices}}},
          {"settings",
           {{"stages", o.stages},
            {"sizes", sizes},
            {"min_seconds", o.min_seconds},
            {"min_frames", o.min_frames},
            {"max_frames", o.max_frames},
            {"warmup_frames", o.warmup_frames},
            {"anchors", o.include_anchor},
            {"setup_probes", o.setup_probes},
            {"load_at_start", results.load_at_start},
            {"load_at_end", results.load_at_end}}},
          {"results", rows},
          {"setup", setups},
          {"targets", targets}};
}

std::string to_markdown(const MachineInfo& machine, const BenchResults& results, const BenchOptions& options) {
  std::string md;
  for (const auto& line : machine_lines(machine)) md += "- " + line + "\n";
  md += "- " + load_line(machine, results) + "\n";
  md += "- " + settings_line(options) + "\n\n";
  md += rows_table(results.rows, true).markdown();
  if (!results.setups.empty()) md += std::string("\n") + kSetupNote + ".\n\n" + setup_table(results.setups).markdown();
  md += "\nTargets (software devices show API overhead, not GPU speed):\n\n" +
        targets_table(check_targets(results.rows)).markdown();
  return md;
}

}  // namespace aquavis::bench
