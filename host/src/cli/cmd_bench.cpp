// aquavis bench: every stage on every backend beside its OpenCV anchor, measured in one run.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "aquavis/bench/bench.hpp"
#include "aquavis/error.hpp"
#include "cli_common.hpp"
#include "json_text.hpp"

namespace aquavis::cli {
namespace {

struct BenchCommand {
  std::string stages = "all", backends, sizes = "320x240,640x480,1280x720,1920x1080", json, markdown, plot;
  bench::BenchOptions defaults;
  double min_seconds = defaults.min_seconds;
  int min_frames = defaults.min_frames, max_frames = defaults.max_frames, warmup = defaults.warmup_frames;
  bool no_anchors = false, no_setup_probes = false;

  static std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) out.push_back(item);
    return out;
  }

  bench::BenchOptions options() const {
    bench::BenchOptions o;
    o.stages = split(stages);
    for (const auto& name : o.stages)
      if (name == "all") o.stages = bench::known_stages();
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
    o.max_frames = max_frames;
    o.warmup_frames = warmup;
    o.include_anchor = !no_anchors;
    o.setup_probes = !no_setup_probes;
    return o;
  }


  void run() const {
    const bench::BenchOptions o = options();
    check_output_folder(json, "--json");
    check_output_folder(markdown, "--markdown");
    check_output_folder(plot, "--plot");
    if (!plot.empty() && std::filesystem::path(plot).extension() != ".png")
      throw Error(ErrorKind::invalid_argument, "--plot " + plot + ": the plot is a PNG; name it FILE.png");
    // Before describe_machine(): the setup probes fork before this process starts any driver.
    const auto results = bench::run(o, [](const std::string& line) { spdlog::info("bench: {}", line); });
    const auto machine = bench::describe_machine();
    bench::print_table(std::cout, machine, results, o);
    if (!json.empty()) {
      write_text_file(json, json_text(bench::to_json(machine, results, o), 2) + "\n", "--json");
      spdlog::info("wrote {}", json);
    }
    if (!markdown.empty()) {
      write_text_file(markdown, bench::to_markdown(machine, results, o), "--markdown");
      spdlog::info("wrote {}", markdown);
    }
    if (!plot.empty()) {
      bench::write_plot(plot, machine, results.rows);
      spdlog::info("wrote {}", plot);
    }
  }
};

}  // namespace

void add_bench_command(CLI::App& app) {
  auto state = std::make_shared<BenchCommand>();
  auto* cmd = app.add_subcommand("bench", "benchmark stages on every backend beside OpenCV, in one run");
  std::string known;
  for (const auto& s : bench::known_stages()) known += (known.empty() ? "" : ",") + s;
  cmd->add_option("--stages", state->stages, "comma-separated stages (" + known + ") or all")->capture_default_str();
  cmd->add_option("--backends", state->backends, "comma-separated backends (default: all available)");
  cmd->add_option("--sizes", state->sizes, "comma-separated WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--json", state->json, "write the results as JSON");
  cmd->add_option("--markdown", state->markdown, "write the results as markdown tables");
  cmd->add_option("--plot", state->plot, "draw frames/s by stage and backend into a PNG");
  cmd->add_option("--min-seconds", state->min_seconds, "time budget of a row: timed frames last at least this long")
      ->capture_default_str();
  cmd->add_option("--min-frames", state->min_frames, "and number at least this many")->capture_default_str();
  cmd->add_option("--max-frames", state->max_frames, "but at most this many")->capture_default_str();
  cmd->add_option("--warmup", state->warmup, "untimed frames after the setup frame (at most; fewer on slow rows)")
      ->capture_default_str();
  cmd->add_flag("--no-anchors", state->no_anchors, "leave out the OpenCV anchors");
  cmd->add_flag("--no-setup-probes", state->no_setup_probes,
                "leave out the cold/warm creation probes (child processes with empty caches)");
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
