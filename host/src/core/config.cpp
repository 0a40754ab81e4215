// The one table of configuration keys (aquavis/config.hpp), and its YAML reader and writer. A key is its
// dotted path, how to reach its field in PipelineParams, its range or names, and its help; the reader,
// the dump, the command line's overrides and the docs' key list are all made from it.
#include "aquavis/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include "aquavis/error.hpp"
#include "background_constants.h"
#include "fct_constants.h"
#include "msrcr_constants.h"
#include "region_constants.h"
#include "siam_constants.h"

namespace aquavis {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// What is wrong with a value; the caller adds where it came from (origin, line, key).
struct BadValue {
  std::string what;
};

// A value as read: one scalar, or the items of a list (a YAML sequence, or comma-separated on a command line).
struct Value {
  std::vector<std::string> items;
  bool list = false;
};

template <class T>
std::string number_text(T v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);  // the shortest text that reads back to v
    return std::string(buf, r.ptr);
  }
}

struct Range {
  double lo = -inf, hi = inf;
  bool lo_open = false, hi_open = false;

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    if (lo == -inf && hi == inf) return "any finite number";
    // (appends, not "literal" + string: GCC 12 reports a false -Wrestrict on the latter)
    std::string out;
    if (hi == inf) return out.append(lo_open ? "> " : ">= ").append(number_text(lo));
    if (lo == -inf) return out.append(hi_open ? "< " : "<= ").append(number_text(hi));
    return out.append(lo_open ? "(" : "[").append(number_text(lo)).append(", ").append(number_text(hi)).append(hi_open ? ")" : "]");
  }
  // "is out of range (must be in [3, 5])", "... (must be > 0)"
  std::string violated_by(const std::string& value) const {
    const bool interval = lo != -inf && hi != inf;
    return value + " is out of range (must be " + (interval ? "in " : "") + text() + ")";
  }
};

Range at_least(double lo) { return {lo, inf, false, false}; }
Range above(double lo) { return {lo, inf, true, false}; }
Range at_most(double hi) { return {-inf, hi, false, false}; }
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)
Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
Range open_range(double lo, double hi) { return {lo, hi, true, true}; }
Range any_number() { return {}; }

const std::string& scalar(const Value& v) {
  if (v.list) throw BadValue{"expected one value, got a list"};
  return v.items.front();
}

// Integers are read as 64-bit, then checked against the key's range and the field's type.
template <class T>
T parse_number(const std::string& text, const Range& range) {
  std::string_view s = text;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const char* end = s.data() + s.size();
  if constexpr (std::is_integral_v<T>) {
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), end, v);
    if (ec == std::errc::result_out_of_range) throw BadValue{range.violated_by(text)};
    if (s.empty() || ec != std::errc() || ptr != end) throw BadValue{"expected an integer, got '" + text + "'"};
    if (!range.contains(double(v))) throw BadValue{range.violated_by(text)};
    if (v < (long long)std::numeric_limits<T>::min() || (v > 0 && (unsigned long long)v > (unsigned long long)std::numeric_limits<T>::max()))
      throw BadValue{text + " is out of range (must be at most " + std::to_string(std::numeric_limits<T>::max()) + ")"};
    return static_cast<T>(v);
  } else {
    T v{};  // parsed in the field's own type: the dump's shortest text reads back to the same bits
    const auto [ptr, ec] = std::from_chars(s.data(), end, v);
    if (text.find("nan") != std::string::npos || text.find("inf") != std::string::npos)  // also YAML's .nan and .inf
      throw BadValue{"'" + text + "' is not a finite number"};
    if (s.empty() || ec == std::errc::invalid_argument || ptr != end) throw BadValue{"expected a number, got '" + text + "'"};
    if (ec == std::errc::result_out_of_range || !std::isfinite(v)) throw BadValue{"'" + text + "' is not a finite number"};
    if (!range.contains(double(v))) throw BadValue{range.violated_by(text)};
    return v;
  }
}

bool parse_bool(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (t == "true" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "no" || t == "off") return false;
  throw BadValue{"expected true or false, got '" + text + "'"};
}

// Names that YAML 1.1 readers take for booleans or null are quoted, so other tools read them as text.
std::string yaml_word(const std::string& s) {
  static const std::set<std::string> special{"y", "n", "yes", "no", "on", "off", "true", "false", "null", "~", ""};
  return special.count(s) ? "\"" + s + "\"" : s;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

struct Key {
  std::string path;  // dotted; a section (a map of keys) has no setter
  std::string help;
  std::string range;
  std::vector<std::string> choices;  // keys of named values
  bool list = false;
  std::function<void(PipelineParams&, const Value&)> set;
  std::function<std::string(const PipelineParams&)> get;
  bool is_section() const { return !set; }
};

template <class Get>
using FieldOf = std::remove_cvref_t<decltype(std::declval<Get>()(std::declval<PipelineParams&>()))>;

Key section(std::string path, std::string help) { return Key{std::move(path), std::move(help), "", {}, false, nullptr, nullptr}; }

template <class Get>
Key number(std::string path, Get get, Range range, std::string help) {
  using T = FieldOf<Get>;
  Key k{std::move(path), std::move(help), range.text(), {}, false, nullptr, nullptr};
  k.set = [get, range](PipelineParams& p, const Value& v) { get(p) = parse_number<T>(scalar(v), range); };
  k.get = [get](const PipelineParams& p) { return number_text(get(p)); };
  return k;
}

template <class Get>
Key flag(std::string path, Get get, std::string help) {
  Key k{std::move(path), std::move(help), "true | false", {}, false, nullptr, nullptr};
  k.set = [get](PipelineParams& p, const Value& v) { get(p) = parse_bool(scalar(v)); };
  k.get = [get](const PipelineParams& p) { return number_text(bool(get(p))); };
  return k;
}

template <class Get, class E = FieldOf<Get>>
Key named(std::string path, Get get, std::vector<std::pair<std::string, E>> names, std::string help) {
  Key k{std::move(path), std::move(help), "", {}, false, nullptr, nullptr};
  for (const auto& n : names) k.choices.push_back(n.first);
  for (const auto& c : k.choices) k.range += (k.range.empty() ? "" : " | ") + c;
  k.set = [get, names, range = k.range](PipelineParams& p, const Value& v) {
    const std::string& text = scalar(v);
    for (const auto& [name, value] : names)
      if (name == text) {
        get(p) = value;
        return;
      }
    throw BadValue{"'" + text + "' is not one of " + range};
  };
  k.get = [get, names](const PipelineParams& p) {
    for (const auto& [name, value] : names)
      if (value == get(p)) return yaml_word(name);
    return std::string("?");
  };
  return k;
}

void any_text(std::string_view) {}

// A text checked by `check`, which throws Error naming what is wrong.
template <class Get>
Key text(std::string path, Get get, void (*check)(std::string_view), std::string range, std::string help) {
  Key k{std::move(path), std::move(help), std::move(range), {}, false, nullptr, nullptr};
  k.set = [get, check](PipelineParams& p, const Value& v) {
    const std::string& t = scalar(v);
    try {
      check(t);
    } catch (const Error& e) {
      throw BadValue{e.what()};
    }
    get(p) = t;
  };
  k.get = [get](const PipelineParams& p) { return quoted(get(p)); };
  return k;
}

template <class Get>
Key number_list(std::string path, Get get, Range item, std::size_t max_items, std::string help) {
  using T = typename FieldOf<Get>::value_type;
  Key k{std::move(path), std::move(help), "1 to " + std::to_string(max_items) + " values, each " + item.text(), {}, true, nullptr, nullptr};
  k.set = [get, item, max_items](PipelineParams& p, const Value& v) {
    if (v.items.empty() || v.items.size() > max_items)
      throw BadValue{"takes 1 to " + std::to_string(max_items) + " values, got " + std::to_string(v.items.size())};
    std::vector<T> out;
    for (const auto& s : v.items) out.push_back(parse_number<T>(s, item));
    get(p) = out;
  };
  k.get = [get](const PipelineParams& p) {
    std::string out = "[";
    for (const auto& x : get(p)) out += (out.size() > 1 ? ", " : "") + number_text(x);
    return out + "]";
  };
  return k;
}

#define AQV_FIELD(member) [](auto& p) -> auto& { return p.member; }

// The table. Sections come before their keys; the dump keeps this order. DetectorParams::download_mask
// is not a key: the outputs decide it (the command line sets it when masks are written).
const std::vector<Key>& table() {
  static const std::vector<Key> keys{
      section("enhance", "Underwater enhancement of every frame (MSRCR: multi-scale retinex with colour restoration)."),
      flag("enhance.enabled", AQV_FIELD(enhance), "Enhance the frames; false feeds the raw frames to detection and tracking."),
      section("enhance.msrcr", "MSRCR parameters."),
      number_list("enhance.msrcr.sigmas", AQV_FIELD(msrcr.sigmas), open_closed(0, 10000), AQV_MSRCR_MAX_SCALES,
                  "Gaussian scales of the retinex (px; the spherical robot's values at 320x240)."),
      number("enhance.msrcr.low_clip_percent", AQV_FIELD(msrcr.low_clip_percent), half_open(0, 100),
             "Colour balance (output balance): percent of pixels saturated to black (low + high < 100)."),
      number("enhance.msrcr.high_clip_percent", AQV_FIELD(msrcr.high_clip_percent), half_open(0, 100),
             "Colour balance (output balance): percent of pixels saturated to white."),
      number("enhance.msrcr.alpha", AQV_FIELD(msrcr.alpha), closed(1, 1000),
             "Colour restoration: CRF_c = ln(alpha * I_c) - ln(sum_k I_k)."),
      named("enhance.msrcr.output", AQV_FIELD(msrcr.output),
            {{"balance", MsrcrOutput::balance}, {"gain", MsrcrOutput::gain_offset}},
            "How the retinex values become pixels: simplest colour balance, or gain * v + offset."),
      number("enhance.msrcr.gain", AQV_FIELD(msrcr.gain), any_number(), "Gain of output gain."),
      number("enhance.msrcr.offset", AQV_FIELD(msrcr.offset), any_number(), "Offset of output gain (grey levels)."),
      flag("enhance.msrcr.gray", AQV_FIELD(msrcr.gray), "Grey-only MSR (the FPGA core's path): no colour restoration, one channel out."),
      number("enhance.msrcr.sigma_reference_width", AQV_FIELD(msrcr.sigma_reference_width), at_least(0),
             "When > 0, the sigmas are multiplied by frame width / this width (px); 0: used as given."),
      number("enhance.msrcr.box_passes", AQV_FIELD(msrcr.box_passes), closed(1, AQV_MSRCR_MAX_BOX_PASSES),
             "Extended-box passes per direction approximating each Gaussian."),

      section("detect", "Moving-target detection: background model, 3x3 morphology, connected regions. It looks for the "
                        "target in detect mode (the idle mode) and keeps running in track mode to verify the track."),
      number("detect.every", AQV_FIELD(detect_every), at_least(1),
             "Idle mode: run the detector on every n-th frame (the others report no regions)."),
      number("detect.downscale", AQV_FIELD(detect.downscale), closed(1, AQV_DOWNSCALE_MAX_FACTOR),
             "Idle mode: detect on the frame reduced by this integer factor (area mean); regions are mapped back to full size."),
      named("detect.target", AQV_FIELD(detect.target),
            {{"largest", TargetRule::largest}, {"nearest-center", TargetRule::nearest_center},
             {"nearest-previous", TargetRule::nearest_previous}},
            "Which region is the target: the largest, the one nearest the image centre, the one nearest the previous target."),
      number("detect.global_change_fraction", AQV_FIELD(detect.global_change_fraction), open_closed(0, 1),
             "Global-change guard: above this share of foreground pixels the frame reports no regions and the model "
             "re-learns; 1 = off."),
      section("detect.background", "The per-pixel background model."),
      named("detect.background.method", AQV_FIELD(detect.background.method),
            {{"gmm", BackgroundMethod::gmm}, {"gbm", BackgroundMethod::gbm}},
            "gmm: adaptive Gaussian mixture (KaewTraKulPong & Bowden); gbm: one Gaussian per pixel."),
      number("detect.background.components", AQV_FIELD(detect.background.components), closed(3, AQV_GMM_MAX_COMPONENTS),
             "K: Gaussian components per pixel (gmm)."),
      number("detect.background.match_sigmas", AQV_FIELD(detect.background.match_sigmas), open_closed(0, 10),
             "A pixel matches a component within this many standard deviations."),
      number("detect.background.background_ratio", AQV_FIELD(detect.background.background_ratio), open_range(0, 1),
             "T: the background is the first components whose weights pass this share."),
      number("detect.background.history", AQV_FIELD(detect.background.history), at_least(1),
             "Warm start: learning rate 1 / min(n, history) (frames)."),
      number("detect.background.learning_rate", AQV_FIELD(detect.background.learning_rate), at_most(1),
             "< 0: the warm-start rule; 0: frozen model; > 0: this fixed rate per frame."),
      number("detect.background.initial_sigma", AQV_FIELD(detect.background.initial_sigma), open_closed(0, 255),
             "Standard deviation of a new component (grey levels)."),
      number("detect.background.min_sigma", AQV_FIELD(detect.background.min_sigma), open_closed(0, 255),
             "Floor of a component's standard deviation (grey levels; <= initial_sigma)."),
      number("detect.background.initial_weight", AQV_FIELD(detect.background.initial_weight), open_range(1e-6, 1),
             "Weight of a component that replaces the least probable one."),
      number("detect.background.foreground_rate_factor", AQV_FIELD(detect.background.foreground_rate_factor), closed(0, 1),
             "gbm: foreground pixels learn at the learning rate times this (absorbs slow changes)."),
      section("detect.regions", "Post-processing of the foreground mask."),
      text("detect.regions.morphology", AQV_FIELD(detect.regions.morphology), &check_morphology,
           "e and d, at most " + std::to_string(AQV_MORPH_MAX_PASSES),
           "3x3 binary morphology passes in order: e erodes, d dilates (\"ed\" opening, \"de\" closing, \"\" none)."),
      number("detect.regions.min_area", AQV_FIELD(detect.regions.min_area), at_least(1),
             "Regions (8-connected) smaller than this are dropped (full-frame pixels)."),

      section("wake", "The wake rule: when to leave detect mode and start the tracker."),
      number("wake.frames", AQV_FIELD(wake_frames), at_least(1), "The target must be found on this many detection frames in a row..."),
      number("wake.area", AQV_FIELD(wake_area), at_least(1), "...with at least this area (full-frame pixels)."),

      section("track", "Track mode: the tracker, started from the detected box at full resolution."),
      named("track.tracker", AQV_FIELD(tracker), {{"fct", TrackerKind::fct}, {"siam", TrackerKind::siam}},
            "fct: the fast compressive tracker; siam: the SiamRPN-style tracker (hand-made features or an ONNX backbone). "
            "Both use track.kalman and track.state.max_predicted."),
      number("track.verify_frames", AQV_FIELD(verify_frames), at_least(0),
             "Back to detect mode when the track overlaps no moving region for this many frames in a row; 0 = no check."),
      section("track.fct", "The fast compressive tracker (Zhang, Zhang & Yang 2014)."),
      number("track.fct.features", AQV_FIELD(track.features), closed(1, AQV_FCT_MAX_FEATURES), "m: random Haar-like features."),
      number("track.fct.min_rects", AQV_FIELD(track.min_rects), closed(1, AQV_FCT_MAX_RECTS),
             "Fewest rectangles per feature (<= max_rects)."),
      number("track.fct.max_rects", AQV_FIELD(track.max_rects), closed(1, AQV_FCT_MAX_RECTS), "Most rectangles per feature."),
      number("track.fct.seed", AQV_FIELD(track.seed), closed(0, 4294967295.0), "Seed of the measurement matrix and the sampling."),
      number("track.fct.positive_radius", AQV_FIELD(track.positive_radius), at_least(1),
             "Training positives: offsets closer than this (px)."),
      number("track.fct.negative_inner", AQV_FIELD(track.negative_inner), at_least(0),
             "Training negatives: offsets from this (px)..."),
      number("track.fct.negative_outer", AQV_FIELD(track.negative_outer), closed(1, 200), "...to below this (px; > negative_inner)."),
      number("track.fct.max_negatives", AQV_FIELD(track.max_negatives), at_least(1), "Most training negatives per frame."),
      number("track.fct.learning_rate", AQV_FIELD(track.learning_rate), half_open(0, 1),
             "lambda: weight of the old classifier in each update."),
      number("track.fct.coarse_radius", AQV_FIELD(track.coarse_radius), closed(1, 200), "Coarse search radius (px)..."),
      number("track.fct.coarse_step", AQV_FIELD(track.coarse_step), at_least(1), "...at this step (px)."),
      number("track.fct.fine_radius", AQV_FIELD(track.fine_radius), closed(1, 200), "Fine search radius around the coarse best (px)..."),
      number("track.fct.fine_step", AQV_FIELD(track.fine_step), at_least(1), "...at this step (px)."),
      number("track.fct.min_sigma", AQV_FIELD(track.min_sigma), above(0), "Floor of a feature's standard deviation (feature units)."),
      section("track.siam", "The SiamRPN-style tracker (Li et al. 2018): feature maps of an exemplar and a search crop, "
                            "up-channel correlation, SiamRPN's proposal selection."),
      number("track.siam.exemplar_cells", AQV_FIELD(siam.exemplar_cells), closed(4, AQV_XCORR_MAX_TEMPLATE),
             "Template maps: this many cells a side (8 x 8 samples each)."),
      number("track.siam.search_cells", AQV_FIELD(siam.search_cells), closed(5, 64),
             "Search maps: this many cells a side (> exemplar_cells)."),
      number("track.siam.context", AQV_FIELD(siam.context), closed(0, 4),
             "Exemplar side sqrt((w + p)(h + p)) with p = context (w + h)."),
      number_list("track.siam.anchor_ratios", AQV_FIELD(siam.anchor_ratios), above(0), 12,
                  "Anchors: width / height ratios at the target's area."),
      number("track.siam.background_offset", AQV_FIELD(siam.background_offset), open_closed(0, 2),
             "Background kernels: crops displaced by this share of the exemplar side."),
      number("track.siam.mask_margin", AQV_FIELD(siam.mask_margin), at_least(0),
             "The kernels see the target's box widened by this many cells."),
      number("track.siam.penalty_k", AQV_FIELD(siam.penalty_k), at_least(0), "Scale/aspect change penalty exp(-(change - 1) k)."),
      number("track.siam.window_influence", AQV_FIELD(siam.window_influence), closed(0, 1),
             "Weight of the cosine window against the penalised class score."),
      number("track.siam.size_rate", AQV_FIELD(siam.size_rate), closed(0, 1), "Size smoothing: share of the new size taken."),
      number("track.siam.max_shift", AQV_FIELD(siam.max_shift), above(0), "Regression: at most this many cells of sub-cell shift..."),
      number("track.siam.max_scale_step", AQV_FIELD(siam.max_scale_step), half_open(0, 1), "...and this relative size change a frame."),
      number("track.siam.nms_iou", AQV_FIELD(siam.nms_iou), open_closed(0, 1),
             "Proposals overlapping a better one by more than this are suppressed."),
      number("track.siam.nms_candidates", AQV_FIELD(siam.nms_candidates), at_least(1), "Best penalised proposals that NMS looks at."),
      number("track.siam.refresh_rate", AQV_FIELD(siam.refresh_rate), closed(0, 1),
             "Template refresh weight on a confident frame; 0: never."),
      number("track.siam.refresh_interval", AQV_FIELD(siam.refresh_interval), at_least(1),
             "At most one refresh every this many frames, with the decay of that many per-frame refreshes."),
      number("track.siam.refresh_score", AQV_FIELD(siam.refresh_score), any_number(), "A frame is confident from this class score..."),
      number("track.siam.distractor_ratio", AQV_FIELD(siam.distractor_ratio), at_least(0),
             "...when its best other proposal scores below this times the best."),
      number("track.siam.min_score", AQV_FIELD(siam.min_score), any_number(), "Below this class score a frame is predicted."),
      text("track.siam.backbone_onnx", AQV_FIELD(siam.backbone_onnx), &any_text, "a file path or \"\"",
           "ONNX backbone (trained weights) run by OpenCV DNN in place of the hand-made features; \"\": hand-made features."),
      section("track.kalman", "Motion prediction of the target's centre (time in frames)."),
      named("track.kalman.model", AQV_FIELD(track.kalman),
            {{"cv", KalmanModel::constant_velocity}, {"ca", KalmanModel::constant_acceleration}, {"imm", KalmanModel::interacting},
             {"off", KalmanModel::off}},
            "imm: constant velocity mixed with holding still (follows steady motion, falls back to the last position on erratic motion); cv: constant velocity; ca: constant acceleration (the amphibious-robot paper); off: search around the last position."),
      number("track.kalman.process_noise", AQV_FIELD(track.process_noise), above(0),
             "q: spectral density of the white acceleration (cv, imm) or jerk (ca) (px^2/frame^k)."),
      number("track.kalman.measurement_noise", AQV_FIELD(track.measurement_noise), above(0),
             "r: variance of a measured position (px^2); imm: also the variance of the still model's random step."),
      number("track.kalman.still_step_rate", AQV_FIELD(track.still_step_rate), closed(0, 1),
             "imm: the still model's step variance follows the measured steps (weight of the newest; 0: stays r). For low frame rates."),
      section("track.state", "Tracking, predicted and lost: the tracker's state from its confidence."),
      number("track.state.min_confidence", AQV_FIELD(track.min_confidence), half_open(0, 10),
             "Below this confidence (score / typical score) a frame is predicted; 0: when the best candidate looks like background."),
      number("track.state.confidence_memory", AQV_FIELD(track.confidence_memory), open_closed(0, 1),
             "Weight of the newest frame in the typical score (exponential mean)."),
      number("track.state.max_predicted", AQV_FIELD(track.max_predicted), at_least(0),
             "Predicted frames in a row before the target is lost (and the pipeline goes back to detect mode)."),

      section("guidance", "Steering from the track box, as the small AUV does it."),
      number("guidance.size_setpoint", AQV_FIELD(guidance.size_setpoint), open_closed(0, 1),
             "Wanted box size: sqrt(box area / frame area); forward below it, back above."),
      number("guidance.dead_band", AQV_FIELD(guidance.dead_band), half_open(0, 1),
             "|offset| and |size ratio - 1| within this: no command on that axis (hold)."),
  };
  return keys;
}

#undef AQV_FIELD

const Key* find_key(std::string_view path) {
  for (const auto& k : table())
    if (k.path == path) return &k;
  return nullptr;
}

const Key& key_or_throw(std::string_view path, std::string_view origin) {
  const Key* k = find_key(path);
  if (!k || k->is_section())
    throw Error(ErrorKind::invalid_argument, std::string(origin) + ": unknown configuration key '" + std::string(path) +
                                                 "' (aquavis config --dump lists them)");
  return *k;
}

std::string parent_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? "" : path.substr(0, dot);
}

std::string name_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string keys_under(const std::string& prefix) {
  std::string out;
  for (const auto& k : table())
    if (parent_of(k.path) == prefix) out += (out.empty() ? "" : ", ") + name_of(k.path);
  return out;
}

std::string where(std::string_view origin, const YAML::Mark& mark) {
  std::string out(origin);
  if (mark.line >= 0) out.append(":").append(std::to_string(mark.line + 1));
  return out;
}

Value value_of(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: return Value{{n.Scalar()}, false};
    case YAML::NodeType::Sequence: {
      Value v{{}, true};
      for (const auto& item : n) {
        if (!item.IsScalar()) throw BadValue{"expected a list of plain values"};
        v.items.push_back(item.Scalar());
      }
      return v;
    }
    case YAML::NodeType::Map: throw BadValue{"expected a value, got a map of keys"};
    default: throw BadValue{"has no value (write \"\" for an empty text)"};
  }
}

void read_map(const YAML::Node& map, const std::string& prefix, PipelineParams& params, std::string_view origin,
              std::set<std::string>& seen) {
  for (const auto& kv : map) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    const std::string path = prefix.empty() ? name : prefix + "." + name;
    const std::string at = where(origin, kv.first.Mark());
    const Key* key = find_key(path);
    if (!key)
      throw Error(ErrorKind::invalid_argument, at + ": " + path + ": unknown key (the keys " +
                                                   (prefix.empty() ? "at the top" : "of " + prefix) + " are " + keys_under(prefix) + ")");
    if (!seen.insert(path).second) throw Error(ErrorKind::invalid_argument, at + ": " + path + ": set twice");
    if (key->is_section()) {
      if (kv.second.IsNull()) continue;  // an empty section
      if (!kv.second.IsMap())
        throw Error(ErrorKind::invalid_argument, at + ": " + path + ": is a section; expected its keys (" + keys_under(path) + ")");
      read_map(kv.second, path, params, origin, seen);
      continue;
    }
    try {
      key->set(params, value_of(kv.second));
    } catch (const BadValue& bad) {
      throw Error(ErrorKind::invalid_argument, where(origin, kv.second.Mark()) + ": " + path + ": " + bad.what);
    }
  }
}

// Wraps `text` into comment lines of at most `width` columns; `tail` (a range) is never split.
void comment(std::ostringstream& out, const std::string& indent, const std::string& text, const std::string& tail = "",
             std::size_t width = 110) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  if (!tail.empty()) words.push_back(tail);
  std::string line;
  for (const auto& word : words) {
    if (!line.empty() && indent.size() + 2 + line.size() + 1 + word.size() > width) {
      out << indent << "# " << line << "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out << indent << "# " << line << "\n";
}

}  // namespace

std::vector<ConfigKeyInfo> config_keys() {
  std::vector<ConfigKeyInfo> out;
  for (const auto& k : table())
    if (!k.is_section()) out.push_back({k.path, k.range, k.help});
  return out;
}

PipelineParams parse_config(std::string_view yaml, std::string_view origin, const PipelineParams& base) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    std::string at(origin);
    if (e.mark.line >= 0) at.append(":").append(std::to_string(e.mark.line + 1)).append(":").append(std::to_string(e.mark.column + 1));
    throw Error(ErrorKind::invalid_argument, at + ": not valid YAML: " + e.msg);
  }
  PipelineParams params = base;
  if (root.IsNull()) return params;  // an empty file: the base as it is
  if (!root.IsMap())
    throw Error(ErrorKind::invalid_argument, std::string(origin) + ": expected a map of keys (" + keys_under("") + ")");
  std::set<std::string> seen;
  read_map(root, "", params, origin, seen);
  try {
    validate(params);
  } catch (const Error& e) {
    throw Error(ErrorKind::invalid_argument, std::string(origin) + ": " + e.what());
  }
  return params;
}

PipelineParams load_config(const std::filesystem::path& file, const PipelineParams& base) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw Error(ErrorKind::io, file.string() + ": " + (std::filesystem::exists(file, ec) ? "not a file" : "no such file"));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ErrorKind::io, file.string() + ": cannot read (permissions?)");
  std::ostringstream text;
  text << in.rdbuf();  // an empty file inserts nothing: an empty configuration
  if (in.bad()) throw Error(ErrorKind::io, file.string() + ": cannot read");
  return parse_config(text.str(), file.string(), base);
}

PipelineParams load_config(const std::filesystem::path& file) { return load_config(file, PipelineParams()); }

PipelineParams parse_config(std::string_view yaml, std::string_view origin) { return parse_config(yaml, origin, PipelineParams()); }

std::string dump_config() { return dump_config(PipelineParams()); }

std::string dump_config(const PipelineParams& params) {
  const PipelineParams defaults;
  std::ostringstream out;
  out << "# aquavis configuration: every parameter of every stage (aquavis config --dump).\n"
         "# Every key is optional; a key left out keeps its default. Load it with aquavis run --config FILE;\n"
         "# command-line options override the file. Unknown keys and values outside their range are errors.\n";
  for (const auto& k : table()) {
    const std::size_t depth = std::size_t(std::count(k.path.begin(), k.path.end(), '.'));
    const std::string indent(2 * depth, ' ');
    if (k.is_section()) {
      if (depth == 0) out << "\n";
      comment(out, indent, k.help);
      out << indent << name_of(k.path) << ":\n";
      continue;
    }
    std::string tail = "Range: " + k.range + ".";
    if (k.get(defaults) != k.get(params)) tail += " Default: " + k.get(defaults) + ".";
    comment(out, indent, k.help, tail);
    out << indent << name_of(k.path) << ": " << k.get(params) << "\n";
  }
  return out.str();
}

void set_config_value(PipelineParams& params, std::string_view key, std::string_view value, std::string_view origin) {
  const Key& k = key_or_throw(key, origin);
  Value v{{}, k.list};
  if (k.list) {
    std::stringstream items{std::string(value)};
    for (std::string item; std::getline(items, item, ',');) v.items.push_back(item);
  } else {
    v.items.emplace_back(value);
  }
  try {
    k.set(params, v);
  } catch (const BadValue& bad) {
    throw Error(ErrorKind::invalid_argument, std::string(origin) + ": " + std::string(key) + ": " + bad.what);
  }
}

std::string config_value(const PipelineParams& params, std::string_view key) {
  return key_or_throw(key, "config_value").get(params);
}

std::vector<std::string> config_choices(std::string_view key) {
  const Key* k = find_key(key);
  return k ? k->choices : std::vector<std::string>{};
}

}  // namespace aquavis
