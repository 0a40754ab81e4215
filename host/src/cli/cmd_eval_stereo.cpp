// aquavis eval stereo SCENE_DIR...: Middlebury scores of the stereo matcher (and, with --anchors, of
// OpenCV's StereoSGBM in its three modes and StereoBM on the same pairs, in the same run): bad-1/2/4 on
// all and non-occluded pixels, density and run time per scene, and the means per split.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"
#include "aquavis/middlebury.hpp"
#include "aquavis/stereo_depth.hpp"
#include "aquavis/stereo_split.hpp"
#include "cli_common.hpp"
#include "json_text.hpp"
#include "key_options.hpp"

namespace aquavis::cli {
namespace {

using Clock = std::chrono::steady_clock;

// OpenCV's matchers as the data README measured them: block 5, P1 = 8 * 25, P2 = 32 * 25, disp12MaxDiff
// 1, uniqueness 10, speckle 100 / 2; StereoBM block 15 on grey images.
struct Anchor {
  const char* name;
  int mode;  // a StereoSGBM mode, or -1 for StereoBM
};
constexpr Anchor kAnchors[] = {{"SGBM", cv::StereoSGBM::MODE_SGBM},
                               {"SGBM_3WAY", cv::StereoSGBM::MODE_SGBM_3WAY},
                               {"HH4", cv::StereoSGBM::MODE_HH4},
                               {"BM", -1}};
constexpr const char* kReferenceAnchor = "SGBM_3WAY";  // issue 17's bar

cv::Ptr<cv::StereoMatcher> make_anchor(const Anchor& a, int num_disparities) {
  if (a.mode < 0) {
    auto bm = cv::StereoBM::create(num_disparities, 15);
    bm->setUniquenessRatio(10), bm->setSpeckleWindowSize(100), bm->setSpeckleRange(2), bm->setDisp12MaxDiff(1);
    return bm;
  }
  return cv::StereoSGBM::create(0, num_disparities, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2, a.mode);
}

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, img.desc.channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<std::uint8_t*>(img.bytes.data()));
}

struct MethodScores {
  middlebury::SceneScores scores;
  double ms = 0;
};

struct SceneResult {
  std::string name;
  otb::Split split;
  bool masked;
  int num_disparities;
  int width, height;
  std::vector<MethodScores> methods;  // aquavis, then the anchors
};

template <class Fn>
double median_ms(int runs, Fn&& fn) {
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = Clock::now();
    fn();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

struct EvalStereoCommand {
  std::vector<std::string> roots;
  std::vector<std::string> sets;
  std::string split = "all", json, markdown_file;
  bool anchors = false, quiet = false;
  int runs = 3;
  DeviceOptions device;

  reference::SgmParams params() const {
    PipelineParams p;
    apply_set_options(sets, p);
    validate(p);
    return p.stereo;
  }

  SceneResult evaluate(const middlebury::Scene& scene, Device& dev, reference::SgmParams p) const {
    const int w = scene.left.desc.width, h = scene.left.desc.height;
    p.min_disparity = 0;
    p.num_disparities = scene.num_disparities();
    SceneResult r{scene.name, middlebury::split_of(scene.name).value_or(otb::Split::all), scene.masked, p.num_disparities, w, h, {}};
    StereoDepth depth(dev, w, h, p);
    HostImage disparity = depth.disparity(scene.left.view(), scene.right.view());  // warm-up: programs, buffers
    MethodScores ours;
    ours.ms = median_ms(runs, [&] { disparity = depth.disparity(scene.left.view(), scene.right.view()); });
    ours.scores = middlebury::score(scene, disparity.view());
    r.methods.push_back(ours);
    if (!anchors) return r;
    const cv::Mat left = as_mat(scene.left), right = as_mat(scene.right);
    cv::Mat left_grey, right_grey;
    cv::cvtColor(left, left_grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, right_grey, cv::COLOR_BGR2GRAY);
    for (const Anchor& a : kAnchors) {
      auto matcher = make_anchor(a, p.num_disparities);
      const cv::Mat& l = a.mode < 0 ? left_grey : left;
      const cv::Mat& rr = a.mode < 0 ? right_grey : right;
      cv::Mat out;
      matcher->compute(l, rr, out);
      MethodScores m;
      m.ms = median_ms(runs, [&] { matcher->compute(l, rr, out); });
      cv::Mat s16;
      out.convertTo(s16, CV_16S);  // BM and SGBM both give CV_16S x 16; negative = none
      m.scores = middlebury::score(scene, ConstImageView{s16.ptr<std::uint8_t>(0), reference::disparity_desc(w, h), std::size_t(s16.step)});
      r.methods.push_back(m);
    }
    return r;
  }

  std::vector<std::string> method_names() const {
    std::vector<std::string> names{"aquavis"};
    if (anchors)
      for (const Anchor& a : kAnchors) names.push_back(a.name);
    return names;
  }

  void run() const {
    const auto wanted = otb::parse_split(split);
    if (!wanted) throw Error(ErrorKind::invalid_argument, "--split: expected all, tuning or validation, got '" + split + "'");
    if (runs < 1) throw Error(ErrorKind::invalid_argument, "--runs must be at least 1");
    const reference::SgmParams p = params();
    for (const auto* out : {&json, &markdown_file})
      if (!out->empty()) check_output_folder(*out, out == &json ? "--json" : "--markdown");
    auto dev = device.open();
    const auto names = method_names();
    std::vector<SceneResult> results;
    for (const auto& root : roots) {
      const middlebury::Scene scene = middlebury::open_scene(root);
      const auto set = middlebury::split_of(scene.name);
      if (*wanted != otb::Split::all && set != *wanted) {
        spdlog::info("{}: not in the {} split, left out", scene.name, otb::to_string(*wanted));
        continue;
      }
      if (!quiet) spdlog::info("{}: {}x{}, {} disparities", scene.name, scene.left.desc.width, scene.left.desc.height, scene.num_disparities());
      results.push_back(evaluate(scene, *dev, p));
    }
    if (results.empty()) throw Error(ErrorKind::invalid_argument, "no scene of the " + split + " split among the folders given");
    report(results, names, *dev);
  }

  void report(const std::vector<SceneResult>& results, const std::vector<std::string>& names, Device& dev) const {
    const auto anchor_of = [](const SceneResult& r, std::size_t m) -> const middlebury::Scores& {
      return r.masked ? r.methods[m].scores.nonocc : r.methods[m].scores.all;
    };
    std::string table = fmt::format("{:<18} {:>6} {:>4}", "scene", "split", "disp");
    for (const auto& n : names) table += fmt::format(" | {:>9} {:>7} {:>7}", n, "dens%", "ms");
    table += "\n";
    nlohmann::json j;
    j["device"] = dev.info().name;
    j["backend"] = std::string(to_string(dev.info().backend));
    j["methods"] = names;
    const std::size_t ref = std::size_t(std::find(names.begin(), names.end(), kReferenceAnchor) - names.begin());
    int worse_scenes = 0;
    for (const SceneResult& r : results) {
      table += fmt::format("{:<18} {:>6} {:>4}", r.name, otb::to_string(r.split), r.num_disparities);
      nlohmann::json js{{"scene", r.name}, {"split", otb::to_string(r.split)}, {"masked", r.masked},
                        {"num_disparities", r.num_disparities}, {"width", r.width}, {"height", r.height}};
      for (std::size_t m = 0; m < names.size(); ++m) {
        const auto& a = anchor_of(r, m);
        table += fmt::format(" | {:>8.2f}% {:>6.1f}% {:>7.1f}", a.bad_percent(1), a.density_percent(), r.methods[m].ms);
        const auto& s = r.methods[m].scores;
        js["methods"][names[m]] = {{"bad2_anchor", a.bad_percent(1)}, {"density", a.density_percent()}, {"ms", r.methods[m].ms},
                                   {"all", {{"bad1", s.all.bad_percent(0)}, {"bad2", s.all.bad_percent(1)}, {"bad4", s.all.bad_percent(2)}, {"density", s.all.density_percent()}}},
                                   {"nonocc", {{"bad1", s.nonocc.bad_percent(0)}, {"bad2", s.nonocc.bad_percent(1)}, {"bad4", s.nonocc.bad_percent(2)}, {"density", s.nonocc.density_percent()}}}};
      }
      if (ref < names.size() && anchor_of(r, 0).bad_percent(1) > anchor_of(r, ref).bad_percent(1) + 1.0) {
        table += "  (> 1 point worse than " + std::string(kReferenceAnchor) + ")";
        ++worse_scenes;
      }
      table += "\n";
      j["scenes"].push_back(js);
    }
    for (otb::Split set : {otb::Split::tuning, otb::Split::validation, otb::Split::all}) {
      std::vector<const SceneResult*> in;
      for (const auto& r : results)
        if (set == otb::Split::all || r.split == set) in.push_back(&r);
      if (in.empty()) continue;
      table += fmt::format("{:<18} {:>6} {:>4}", fmt::format("mean ({})", in.size()), otb::to_string(set), "");
      for (std::size_t m = 0; m < names.size(); ++m) {
        double bad = 0, dens = 0, ms = 0, bad_all = 0, bad_nonocc = 0;
        for (const SceneResult* r : in) {
          bad += anchor_of(*r, m).bad_percent(1), dens += anchor_of(*r, m).density_percent(), ms += r->methods[m].ms;
          bad_all += r->methods[m].scores.all.bad_percent(1), bad_nonocc += r->methods[m].scores.nonocc.bad_percent(1);
        }
        const double n = double(in.size());
        table += fmt::format(" | {:>8.2f}% {:>6.1f}% {:>7.1f}", bad / n, dens / n, ms / n);
        j["means"][otb::to_string(set)][names[m]] = {{"scenes", in.size()}, {"bad2_anchor", bad / n}, {"density", dens / n}, {"ms", ms / n},
                                                     {"bad2_all", bad_all / n}, {"bad2_nonocc", bad_nonocc / n}};
      }
      table += "\n";
    }
    table += "bad-2.0 (% of scored pixels off by > 2 px or without a disparity; non-occluded where the scene has a mask, else all "
             "known pixels), density of the same pixels, median ms of " + std::to_string(runs) + " runs\n";
    if (ref < names.size()) table += fmt::format("scenes more than 1 point worse than {}: {}\n", kReferenceAnchor, worse_scenes);
    std::fputs(table.c_str(), stdout);
    std::fflush(stdout);
    if (!json.empty()) write_text_file(json, json_text(j, 2) + "\n", "--json");
    if (!markdown_file.empty()) write_text_file(markdown_file, "```\n" + table + "```\n", "--markdown");
  }
};

}  // namespace

void add_eval_stereo_command(CLI::App& eval) {
  auto state = std::make_shared<EvalStereoCommand>();
  auto* cmd = eval.add_subcommand("stereo", "Middlebury bad-1/2/4 and density of the stereo matcher over one or more scenes");
  cmd->add_option("SCENE_DIR", state->roots, "Middlebury scene folders (2001, v2 evaluation, 2005, 2006, 2014 layouts)")->required();
  cmd->add_flag("--anchors", state->anchors, "also run OpenCV's StereoSGBM (SGBM, SGBM_3WAY, HH4) and StereoBM on the same pairs");
  cmd->add_option("--split", state->split, "score only the scenes of this set of the shared split: all, tuning or validation")
      ->capture_default_str();
  cmd->add_option("--set", state->sets, "KEY=VALUE: a stereo.* configuration key (repeatable); num_disparities is each scene's");
  cmd->add_option("--runs", state->runs, "timed runs per method and scene (the median is reported)")->capture_default_str();
  cmd->add_option("--json", state->json, "write every score as JSON");
  cmd->add_option("--markdown", state->markdown_file, "write the table as markdown");
  cmd->add_flag("-q,--quiet", state->quiet, "no per-scene log lines");
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
