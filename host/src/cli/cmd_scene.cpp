// aquavis scene OUT_DIR: writes the built-in synthetic underwater scene as an OTB-style sequence (img/ and
// groundtruth_rect.txt, 1-based x,y,w,h), so that `eval track`, `track` and `run` can be checked on a
// sequence with a known target path that is not one of the public benchmark sequences: the smooth
// figure-of-eight, or (--path wander) a burst-and-glide path that differs with every seed.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "cli_common.hpp"

namespace aquavis::cli {

namespace {

struct SceneOptions {
  std::string out;
  std::string path = "figure-eight";
  SyntheticSceneParams scene;
};

FishPath parse_path(const std::string& name) { return name == "wander" ? FishPath::wander : FishPath::figure_eight; }

void write_scene(SceneOptions& o) {
  o.scene.path = parse_path(o.path);  // the option's check admits only figure-eight and wander
  const SyntheticScene scene(o.scene);
  const std::filesystem::path root(o.out);
  std::error_code ec;
  std::filesystem::create_directories(root / "img", ec);
  if (ec) throw Error(ErrorKind::io, "cannot create " + (root / "img").string() + ": " + ec.message());
  const auto sink = io::open_sink(root / "img", io::MediaKind::folder, o.scene.fps);
  // The truth is written last, to a temporary name, so a folder with groundtruth_rect.txt is complete.
  const std::filesystem::path truth = root / "groundtruth_rect.txt", partial = root / "groundtruth_rect.txt.partial";
  std::ofstream rows(partial);
  if (!rows) throw Error(ErrorKind::io, "cannot write " + partial.string());
  // A failure below leaves no temporary truth behind (the frames written stay: each is whole).
  struct RemoveUnlessRenamed {
    const std::filesystem::path& path;
    bool renamed = false;
    ~RemoveUnlessRenamed() {
      std::error_code ignored;
      if (!renamed) std::filesystem::remove(path, ignored);
    }
  } cleanup{partial};
  for (int i = 0; i < o.scene.frames; ++i) {
    sink->write(io::Frame{scene.frame(i), fmt::format("{:04d}.png", i + 1), i, i / o.scene.fps});
    const Box b = scene.target_box(i);
    rows << fmt::format("{:.2f},{:.2f},{:.2f},{:.2f}\n", b.x + 1, b.y + 1, b.w, b.h);  // OTB files are 1-based
  }
  sink->close();
  rows.close();
  if (!rows) throw Error(ErrorKind::io, "cannot write " + partial.string() + " (disk full?)");
  std::filesystem::rename(partial, truth, ec);
  if (ec) throw Error(ErrorKind::io, "cannot rename " + partial.string() + " to " + truth.string() + ": " + ec.message());
  cleanup.renamed = true;
  spdlog::info("scene: {} frames of {}x{} (seed {}, speed {}, path {}) in {}", o.scene.frames, o.scene.width, o.scene.height,
               o.scene.seed, o.scene.speed, o.path, root.string());
}

}  // namespace

void add_scene_command(CLI::App& app) {
  auto options = std::make_shared<SceneOptions>();
  auto* cmd = app.add_subcommand("scene", "write the built-in synthetic underwater scene as an OTB sequence (img/, groundtruth_rect.txt)");
  cmd->add_option("OUT_DIR", options->out, "folder to write (created)")->required();
  cmd->add_option("--frames", options->scene.frames, "number of frames")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--width", options->scene.width, "frame width (px)")->check(CLI::Range(16, 8192))->capture_default_str();
  cmd->add_option("--height", options->scene.height, "frame height (px)")->check(CLI::Range(16, 8192))->capture_default_str();
  cmd->add_option("--fps", options->scene.fps, "frame rate the scene is sampled at")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--path", options->path,
                  "the fish's path: figure-eight (the same loop for every seed) or wander (burst-and-glide drawn from the seed)")
      ->check(CLI::IsMember({"figure-eight", "wander"}))
      ->capture_default_str();
  cmd->add_option("--speed", options->scene.speed, "the fish's speed along its path (1: one figure-of-eight in 9 s, bursts up to 85 px/s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--seed", options->scene.seed, "seed of the seabed, rocks, plants and caustics (and of the wander path)")->capture_default_str();
  cmd->callback([options] { write_scene(*options); });
}

}  // namespace aquavis::cli
