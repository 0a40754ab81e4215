// aquavis bench: every stage on every backend beside its OpenCV anchor, measured in one run.
#include <spdlog/spdlog.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include "aquavis/bench/bench.hpp"
#include "aquavis/error.hpp"
#include "cli_common.hpp"

namespace aquavis::cli {
namespace {

struct BenchCommand {
  std::string stages = "enhance", backends, sizes = "320x240,640x480", json, markdown;
  double min_seconds = 1.0;
  int min_frames = 15;

  static std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) out.push_back(item);
    return out;
  }

  void run() const {
    bench::BenchOptions o;
    o.stages = split(stages);
    for (const auto& b : split(backends)) {
      auto parsed = parse_backend(b);
      if (!parsed) throw Error(ErrorKind::invalid_argument, "--backends: unknown backend '" + b + "' (cpu, vulkan, opencl)");
      o.backends.push_back(*parsed);
    }
    o.sizes.clear();
    for (const auto& s : split(sizes)) {
      int w = 0, h = 0;
      char x = 0;
      std::istringstream in(s);
      if (!(in >> w >> x >> h) || x != 'x' || w < 1 || h < 1 || !in.eof())
        throw Error(ErrorKind::invalid_argument, "--sizes: '" + s + "' is not WIDTHxHEIGHT");
      o.sizes.emplace_back(w, h);
    }
    o.min_seconds = min_seconds;
    o.min_frames = min_frames;
    const auto machine = bench::describe_machine();
    const auto rows = bench::run(o, [](const std::string& line) { spdlog::info("bench: {}", line); });
    bench::print_table(std::cout, machine, rows);
    auto write = [](const std::string& path, const std::string& text) {
      std::ofstream f(path);
      if (!(f << text)) throw Error(ErrorKind::io, path + ": cannot write");
      spdlog::info("wrote {}", path);
    };
    if (!json.empty()) write(json, bench::to_json(machine, rows).dump(2) + "\n");
    if (!markdown.empty()) write(markdown, bench::to_markdown(machine, rows));
  }
};

}  // namespace

void add_bench_command(CLI::App& app) {
  auto state = std::make_shared<BenchCommand>();
  auto* cmd = app.add_subcommand("bench", "benchmark stages on every backend beside OpenCV, in one run");
  cmd->add_option("--stages", state->stages, "comma-separated stages")->capture_default_str();
  cmd->add_option("--backends", state->backends, "comma-separated backends (default: all available)");
  cmd->add_option("--sizes", state->sizes, "comma-separated WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--json", state->json, "write the results as JSON");
  cmd->add_option("--markdown", state->markdown, "write the results as a markdown table");
  cmd->add_option("--min-seconds", state->min_seconds, "measure each row for at least this long")->capture_default_str();
  cmd->add_option("--min-frames", state->min_frames, "and at least this many frames")->capture_default_str();
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
