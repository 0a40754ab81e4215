// The speed targets of the issues, checked on a run's rows. Adding one is one line in kTargets.
#include <fmt/format.h>

#include <algorithm>

#include "aquavis/bench/bench.hpp"

namespace aquavis::bench {
namespace {

enum class Rule {
  min_ratio_to_anchor,  // the row's ratio_to_anchor >= threshold
  min_fps,              // the row's fps >= threshold
  max_slowdown_vs,      // the row's median <= threshold x the median of the `versus` impl's row
  min_speedup_vs,       // the row's fps >= threshold x the fps of the `versus` impl's row
  max_ms,               // the row's median <= threshold ms
};

struct Target {
  const char* issue;
  const char* text;
  const char* stage;
  const char* variant;
  const char* impl;
  int width, height;
  Rule rule;
  double threshold;
  const char* versus = nullptr;
};

constexpr Target kTargets[] = {
    {"issue 2", "CPU MSRCR >= 20x the OpenCV float-GaussianBlur MSRCR at 640x480", "enhance", "", "cpu", 640, 480,
     Rule::min_ratio_to_anchor, 20},
    {"issue 2", "OpenCL MSRCR within 1.5x of the CPU path at 640x480", "enhance", "", "opencl", 640, 480,
     Rule::max_slowdown_vs, 1.5, "cpu"},
    {"issue 3", "CPU GMM >= 3x bgsegm MOG at 640x480 grey", "gmm", "grey", "cpu", 640, 480, Rule::min_ratio_to_anchor, 3},
    {"issue 3", "OpenCL GMM within 1.5x of the CPU path at 640x480 grey", "gmm", "grey", "opencl", 640, 480,
     Rule::max_slowdown_vs, 1.5, "cpu"},
    {"issue 16", "CPU GMM colour K=4 <= 0.8 ms at 640x480", "gmm", "colour", "cpu", 640, 480, Rule::max_ms, 0.8},
    {"issue 16", "CPU GMM colour K=4 >= 2x MOG2 colour at 640x480, same run", "gmm", "colour", "cpu", 640, 480,
     Rule::min_speedup_vs, 2, "opencv_mog2"},
    {"issue 4", "FCT track on the CPU >= 1000 fps at 320x240", "track", "grey", "cpu_fct", 320, 240, Rule::min_fps, 1000},
    {"issue 6", "pipeline enhance + detect on the CPU >= 500 fps at 320x240", "pipeline", "enhance+detect", "cpu", 320,
     240, Rule::min_fps, 500},
    {"issue 6", "pipeline enhance + track on the CPU >= 300 fps at 320x240", "pipeline", "enhance+track", "cpu", 320, 240,
     Rule::min_fps, 300},
    // The learned tracker (cpu_nano: its default engine on the CPU backend, aquavis's kernels), both halves of the target.
    {"issue 15", "learned tracker on the CPU backend >= 100 fps at 320x240", "track", "grey", "cpu_nano", 320, 240,
     Rule::min_fps, 100},
    {"issue 15", "learned tracker on the CPU backend >= 1.5x CSRT's fps at 320x240, same run", "track", "grey", "cpu_nano",
     320, 240, Rule::min_speedup_vs, 1.5, "opencv_csrt"},
    {"issue 17", "CPU stereo (8 paths) at least as fast as StereoSGBM MODE_SGBM_3WAY at 450x375 / 64 disparities, same run",
     "stereo", "64d", "cpu", 450, 375, Rule::min_ratio_to_anchor, 1.0},
    {"issue 17", "OpenCL stereo within 1.5x of the CPU backend at 450x375 / 64 disparities", "stereo", "64d", "opencl", 450,
     375, Rule::max_slowdown_vs, 1.5, "cpu"},
};

// The fastest row of `impl` for the target's stage, variant and size (several devices may share a backend).
const BenchRow* find(const std::vector<BenchRow>& rows, const Target& t, const char* impl) {
  const BenchRow* best = nullptr;
  for (const auto& r : rows)
    if (r.stage == t.stage && r.variant == t.variant && r.impl == impl && r.width == t.width && r.height == t.height &&
        r.median_ms > 0 && (!best || r.median_ms < best->median_ms))
      best = &r;
  return best;
}

std::string ms(double v) { return v < 10 ? fmt::format("{:.3f} ms", v) : fmt::format("{:.1f} ms", v); }

}  // namespace

std::vector<TargetCheck> check_targets(const std::vector<BenchRow>& rows) {
  std::vector<TargetCheck> checks;
  for (const auto& t : kTargets) {
    TargetCheck c{t.issue, t.text, "not measured", std::nullopt};
    if (const BenchRow* r = find(rows, t, t.impl)) switch (t.rule) {
        case Rule::min_ratio_to_anchor:
          if (r->ratio_to_anchor > 0) {
            c.met = r->ratio_to_anchor >= t.threshold;
            c.measured = fmt::format("{:.2f}x ({} vs {})", r->ratio_to_anchor, ms(r->median_ms),
                                     ms(r->median_ms * r->ratio_to_anchor));
          }
          break;
        case Rule::min_fps:
          c.met = r->fps >= t.threshold;
          c.measured = fmt::format("{:.0f} fps ({})", r->fps, ms(r->median_ms));
          break;
        case Rule::max_ms:
          c.met = r->median_ms <= t.threshold;
          c.measured = ms(r->median_ms);
          break;
        case Rule::max_slowdown_vs:
          if (const BenchRow* v = find(rows, t, t.versus)) {
            const double slowdown = r->median_ms / v->median_ms;
            c.met = slowdown <= t.threshold;
            c.measured = fmt::format("{:.2f}x the {} time ({} vs {})", slowdown, t.versus, ms(r->median_ms),
                                     ms(v->median_ms));
          }
          break;
        case Rule::min_speedup_vs:
          if (const BenchRow* v = find(rows, t, t.versus)) {
            const double speedup = r->fps / v->fps;
            c.met = speedup >= t.threshold;
            c.measured = fmt::format("{:.2f}x the {} fps ({:.0f} vs {:.0f} fps)", speedup, t.versus, r->fps, v->fps);
          }
          break;
      }
    checks.push_back(std::move(c));
  }
  return checks;
}

}  // namespace aquavis::bench
