// The one table of configuration keys' ranges and help (aquavis/param_ranges.hpp). The ranges that the
// kernels bound come from their constants, so the dump, the YAML reader and validate() move with them.
#include "aquavis/param_ranges.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

#include "aquavis/error.hpp"

#include "background_constants.h"
#include "fct_constants.h"
#include "msrcr_constants.h"
#include "region_constants.h"
#include "siam_constants.h"
#include "stereo_constants.h"

namespace aquavis {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // the shortest text that reads back to v
  return std::string(buf, r.ptr);
}

ParamRange at_least(double lo) { return {lo, inf, false, false}; }
ParamRange above(double lo) { return {lo, inf, true, false}; }
ParamRange at_most(double hi) { return {-inf, hi, false, false}; }
ParamRange closed(double lo, double hi) { return {lo, hi, false, false}; }
ParamRange half_open(double lo, double hi) { return {lo, hi, false, true}; }    // [lo, hi)
ParamRange open_closed(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
ParamRange open_range(double lo, double hi) { return {lo, hi, true, true}; }
ParamRange any_number() { return {}; }

ParamSpec section(std::string path, std::string help) { return {std::move(path), std::move(help), std::nullopt, 0, ""}; }
// A flag or a key of named values: the names are config.cpp's, next to the values they stand for.
ParamSpec other(std::string path, std::string help) { return {std::move(path), std::move(help), std::nullopt, 0, ""}; }
ParamSpec number(std::string path, ParamRange range, std::string help) {
  return {std::move(path), std::move(help), range, 0, ""};
}
ParamSpec list(std::string path, ParamRange item, std::size_t max_items, std::string help) {
  return {std::move(path), std::move(help), item, max_items, ""};
}
ParamSpec text(std::string path, std::string values, std::string help) {
  return {std::move(path), std::move(help), std::nullopt, 0, std::move(values)};
}

// The initial weight's floor is the kernels' float constant; the bound is written as the decimal that
// rounds to it, so that the range reads "(1e-06, 1)" (a float and this double bound agree on every float).
constexpr double gmm_min_weight = 1e-6;
static_assert(float(gmm_min_weight) == AQV_GMM_MIN_WEIGHT);

}  // namespace

std::string ParamRange::text() const {
  if (lo == -inf && hi == inf) return "any finite number";
  // (appends, not "literal" + string: GCC 12 reports a false -Wrestrict on the latter)
  std::string out;
  if (hi == inf) return out.append(lo_open ? "> " : ">= ").append(number_text(lo));
  if (lo == -inf) return out.append(hi_open ? "< " : "<= ").append(number_text(hi));
  return out.append(lo_open ? "(" : "[").append(number_text(lo)).append(", ").append(number_text(hi)).append(hi_open ? ")" : "]");
}

std::string ParamRange::requirement() const {
  const bool interval = lo != -inf && hi != inf;
  std::string out = interval ? "in " : "";
  return out.append(text());
}

// Sections come before their keys, in the dump's order (config.cpp's table decides that order).
const std::vector<ParamSpec>& param_specs() {
  static const std::vector<ParamSpec> specs{
      section("enhance", "Underwater enhancement of every frame (MSRCR: multi-scale retinex with colour restoration)."),
      other("enhance.enabled", "Enhance the frames; false feeds the raw frames to detection and tracking."),
      section("enhance.msrcr", "MSRCR parameters."),
      list("enhance.msrcr.sigmas", open_closed(0, 10000), AQV_MSRCR_MAX_SCALES,
           "Gaussian scales of the retinex (px; the spherical robot's values at 320x240)."),
      number("enhance.msrcr.low_clip_percent", half_open(0, 100),
             "Colour balance (output balance): percent of pixels saturated to black (low + high < 100)."),
      number("enhance.msrcr.high_clip_percent", half_open(0, 100),
             "Colour balance (output balance): percent of pixels saturated to white."),
      number("enhance.msrcr.alpha", closed(1, 1000), "Colour restoration: CRF_c = ln(alpha * I_c) - ln(sum_k I_k)."),
      other("enhance.msrcr.output", "How the retinex values become pixels: simplest colour balance, or gain * v + offset."),
      number("enhance.msrcr.gain", any_number(), "Gain of output gain."),
      number("enhance.msrcr.offset", any_number(), "Offset of output gain (grey levels)."),
      other("enhance.msrcr.gray", "Grey-only MSR (the FPGA core's path): no colour restoration, one channel out."),
      number("enhance.msrcr.sigma_reference_width", at_least(0),
             "When > 0, the sigmas are multiplied by frame width / this width (px); 0: used as given."),
      number("enhance.msrcr.box_passes", closed(1, AQV_MSRCR_MAX_BOX_PASSES),
             "Extended-box passes per direction approximating each Gaussian."),

      section("detect",
              "Moving-target detection: background model, 3x3 morphology, connected regions. It looks for the "
              "target in detect mode (the idle mode) and keeps running in track mode to verify the track."),
      number("detect.every", at_least(1), "Idle mode: run the detector on every n-th frame (the others report no regions)."),
      number("detect.downscale", closed(1, AQV_DOWNSCALE_MAX_FACTOR),
             "Idle mode: detect on the frame reduced by this integer factor (area mean); regions are mapped back to full size."),
      other("detect.target",
            "Which region is the target: the largest, the one nearest the image centre, the one nearest the previous target."),
      number("detect.global_change_fraction", open_closed(0, 1),
             "Global-change guard: above this share of foreground pixels the frame reports no regions and the model "
             "re-learns; 1 = off."),
      section("detect.background", "The per-pixel background model."),
      other("detect.background.method", "gmm: adaptive Gaussian mixture (KaewTraKulPong & Bowden); gbm: one Gaussian per pixel."),
      number("detect.background.components", closed(3, AQV_GMM_MAX_COMPONENTS), "K: Gaussian components per pixel (gmm)."),
      number("detect.background.match_sigmas", open_closed(0, 10),
             "A pixel matches a component within this many standard deviations."),
      number("detect.background.background_ratio", open_range(0, 1),
             "T: the background is the first components whose weights pass this share."),
      number("detect.background.history", at_least(1), "Warm start: learning rate 1 / min(n, history) (frames)."),
      number("detect.background.learning_rate", at_most(1),
             "< 0: the warm-start rule; 0: frozen model; > 0: this fixed rate per frame."),
      number("detect.background.initial_sigma", open_closed(0, 255), "Standard deviation of a new component (grey levels)."),
      number("detect.background.min_sigma", open_closed(0, 255),
             "Floor of a component's standard deviation (grey levels; <= initial_sigma)."),
      number("detect.background.initial_weight", open_range(gmm_min_weight, 1),
             "Weight of a component that replaces the least probable one."),
      number("detect.background.foreground_rate_factor", closed(0, 1),
             "gbm: foreground pixels learn at the learning rate times this (absorbs slow changes)."),
      other("detect.background.shadows",
            "Re-label foreground shadows (MOG2's test): a darker copy of a background component, brightness ratio in "
            "[shadow_tau, 1] and colour distortion within match_sigmas, gets shadow_label."),
      number("detect.background.shadow_tau", open_range(0, 1),
             "Shadows: the darkest shadow, as a share of the background's brightness (MOG2's tau)."),
      other("detect.background.shadow_label",
            "Shadows: the mask value of a shadow pixel (0: background; 127: OpenCV's shadow value). Regions take 255 only."),
      section("detect.regions", "Post-processing of the foreground mask."),
      text("detect.regions.morphology", "e and d, at most " + std::to_string(AQV_MORPH_MAX_PASSES),
           "3x3 binary morphology passes in order: e erodes, d dilates (\"ed\" opening, \"de\" closing, \"\" none)."),
      number("detect.regions.min_area", at_least(1), "Regions (8-connected) smaller than this are dropped (full-frame pixels)."),
      other("detect.regions.mask_min_area",
            "Also clear the dropped regions from the mask (what --masks writes and CDnet scoring reads); false keeps "
            "them in the mask."),

      section("wake", "The wake rule: when to leave detect mode and start the tracker."),
      number("wake.frames", at_least(1), "The target must be found on this many detection frames in a row..."),
      number("wake.area", at_least(1), "...with at least this area (full-frame pixels)."),

      section("track", "Track mode: the tracker, started from the detected box at full resolution."),
      other("track.tracker",
            "fct: the fast compressive tracker; siam: the SiamRPN-style tracker (hand-made features or an ONNX backbone); "
            "nano: NanoTrack v2's trained weights (the learned tracker; track.nano.engine runs it). fct and siam use "
            "track.kalman; all use track.state.max_predicted."),
      number("track.verify_frames", at_least(0),
             "Back to detect mode when the track overlaps no moving region for this many frames in a row; 0 = no check."),
      section("track.fct", "The fast compressive tracker (Zhang, Zhang & Yang 2014)."),
      number("track.fct.features", closed(1, AQV_FCT_MAX_FEATURES), "m: random Haar-like features."),
      number("track.fct.min_rects", closed(1, AQV_FCT_MAX_RECTS), "Fewest rectangles per feature (<= max_rects)."),
      number("track.fct.max_rects", closed(1, AQV_FCT_MAX_RECTS), "Most rectangles per feature."),
      number("track.fct.seed", closed(0, 4294967295.0), "Seed of the measurement matrix and the sampling."),
      number("track.fct.positive_radius", at_least(1), "Training positives: offsets closer than this (px)."),
      number("track.fct.negative_inner", at_least(0), "Training negatives: offsets from this (px)..."),
      number("track.fct.negative_outer", closed(1, 200), "...to below this (px; > negative_inner)."),
      number("track.fct.max_negatives", at_least(1), "Most training negatives per frame."),
      number("track.fct.learning_rate", half_open(0, 1), "lambda: weight of the old classifier in each update."),
      number("track.fct.coarse_radius", closed(1, 200), "Coarse search radius (px)..."),
      number("track.fct.coarse_step", at_least(1), "...at this step (px)."),
      number("track.fct.fine_radius", closed(1, 200), "Fine search radius around the coarse best (px)..."),
      number("track.fct.fine_step", at_least(1), "...at this step (px)."),
      number("track.fct.min_sigma", above(0), "Floor of a feature's standard deviation (feature units)."),
      section("track.siam",
              "The SiamRPN-style tracker (Li et al. 2018): feature maps of an exemplar and a search crop, "
              "up-channel correlation, SiamRPN's proposal selection."),
      number("track.siam.exemplar_cells", closed(4, AQV_XCORR_MAX_TEMPLATE),
             "Template maps: this many cells a side (8 x 8 samples each)."),
      number("track.siam.search_cells", closed(5, 64), "Search maps: this many cells a side (> exemplar_cells)."),
      number("track.siam.context", closed(0, 4), "Exemplar side sqrt((w + p)(h + p)) with p = context (w + h)."),
      list("track.siam.anchor_ratios", above(0), 12, "Anchors: width / height ratios at the target's area."),
      number("track.siam.background_offset", open_closed(0, 2),
             "Background kernels: crops displaced by this share of the exemplar side."),
      number("track.siam.mask_margin", at_least(0), "The kernels see the target's box widened by this many cells."),
      number("track.siam.penalty_k", at_least(0), "Scale/aspect change penalty exp(-(change - 1) k)."),
      number("track.siam.window_influence", closed(0, 1), "Weight of the cosine window against the penalised class score."),
      number("track.siam.size_rate", closed(0, 1), "Size smoothing: share of the new size taken."),
      number("track.siam.max_shift", above(0), "Regression: at most this many cells of sub-cell shift..."),
      number("track.siam.max_scale_step", half_open(0, 1), "...and this relative size change a frame."),
      number("track.siam.nms_iou", open_closed(0, 1), "Proposals overlapping a better one by more than this are suppressed."),
      number("track.siam.nms_candidates", at_least(1), "Best penalised proposals that NMS looks at."),
      number("track.siam.refresh_rate", closed(0, 1), "Template refresh weight on a confident frame; 0: never."),
      number("track.siam.refresh_interval", at_least(1),
             "At most one refresh every this many frames, with the decay of that many per-frame refreshes."),
      number("track.siam.refresh_score", any_number(), "A frame is confident from this class score..."),
      number("track.siam.distractor_ratio", at_least(0), "...when its best other proposal scores below this times the best."),
      number("track.siam.min_score", any_number(), "Below this class score a frame is predicted."),
      text("track.siam.backbone_onnx", "a file path or \"\"",
           "ONNX backbone (trained weights) run by OpenCV DNN in place of the hand-made features; \"\": hand-made features."),
      section("track.nano",
              "The learned Siamese tracker: NanoTrack v2 (trained weights, run by OpenCV DNN or aquavis's kernels) with its "
              "published tracking procedure; the defaults are the model's own (docs/nano.md)."),
      number("track.nano.context", closed(0, 4), "Template side sqrt((w + p)(h + p)) with p = context (w + h)."),
      number("track.nano.window_influence", closed(0, 1), "Weight of the cosine window against the penalised score."),
      number("track.nano.penalty_k", at_least(0), "Scale/aspect change penalty exp(-(r_c s_c - 1) k)."),
      number("track.nano.size_rate", closed(0, 1), "Size smoothing: penalty x score x this share of the new size is taken."),
      number("track.nano.min_size", closed(1, 1000), "The box's width and height stay at least this (px)."),
      number("track.nano.min_score", closed(0, 1), "Below this score (softmax, 0..1) a frame is predicted."),
      text("track.nano.model", "a folder or \"\"",
           "A folder with nanotrack_backbone*.onnx and nanotrack_head*.onnx (a head OpenCV 4.6 refuses is prepared "
           "with python3-onnx); \"\": the shipped NanoTrack v2."),
      other("track.nano.engine",
            "Who runs the networks: aquavis: aquavis's conv2d / squeeze-excite / xcorr kernels on the tracker's device (any "
            "backend); opencv: OpenCV DNN on the host CPU; auto: aquavis (the faster on every backend measured)."),
      section("track.kalman", "Motion prediction of the target's centre (time in frames)."),
      other("track.kalman.model",
            "imm: constant velocity mixed with holding still (follows steady motion, falls back to the last position on erratic "
            "motion); cv: constant velocity; ca: constant acceleration (the amphibious-robot paper); off: search around the last "
            "position."),
      number("track.kalman.process_noise", above(0),
             "q: spectral density of the white acceleration (cv, imm) or jerk (ca) (px^2/frame^k)."),
      number("track.kalman.measurement_noise", above(0),
             "r: variance of a measured position (px^2); imm: also the variance of the still model's random step."),
      number("track.kalman.still_step_rate", closed(0, 1),
             "imm: the still model's step variance follows the measured steps (weight of the newest; 0: stays r). For low frame "
             "rates."),
      number("track.kalman.gate", closed(0, 1000),
             "fct: search at the prediction only while the moving model's normalised innovation (chi-square, 2 dof) is at "
             "most this, on the last frame and on average; else at the last position. 0: always at the prediction."),
      section("track.state", "Tracking, predicted and lost: the tracker's state from its confidence."),
      number("track.state.min_confidence", half_open(0, 10),
             "Below this confidence (score / typical score) a frame is predicted; 0: when the best candidate looks like "
             "background."),
      number("track.state.confidence_memory", open_closed(0, 1),
             "Weight of the newest frame in the typical score (exponential mean)."),
      number("track.state.max_predicted", at_least(0),
             "Predicted frames in a row before the target is lost (and the pipeline goes back to detect mode)."),

      section("guidance", "Steering from the track box, as the small AUV does it."),
      number("guidance.size_setpoint", open_closed(0, 1),
             "Wanted box size: sqrt(box area / frame area); forward below it, back above."),
      number("guidance.dead_band", half_open(0, 1),
             "|offset| and |size ratio - 1| (or |range ratio - 1|) within this: no command on that axis (hold)."),
      number("guidance.range_setpoint", at_least(0),
             "Stereo source: wanted range to the target (median depth in its box, the rig's units, e.g. m); forward when "
             "farther by more than the dead band (as a fraction), back when nearer. Frames whose range is unknown hold "
             "the box size. 0: off, always the box size."),

      section("stereo", "Dense disparity by semi-global matching (census 9x7 costs), for a stereo source and `aquavis stereo`."),
      number("stereo.min_disparity", at_least(0), "Smallest disparity searched (px)."),
      number("stereo.num_disparities", closed(1, AQV_STEREO_MAX_DISPARITIES), "Disparities searched: min_disparity .. + this - 1."),
      number("stereo.paths", closed(4, 8), "Aggregation paths: 4 (horizontal, vertical) or 8 (and the diagonals)."),
      number("stereo.p1", closed(0, AQV_STEREO_MAX_P2), "Penalty of a one-pixel disparity step along a path (census bits)."),
      number("stereo.p2", closed(0, AQV_STEREO_MAX_P2), "Penalty of a larger step (>= p1)."),
      number("stereo.p2_gradient", closed(0, 255), "g > 0: P2 * g / (g + |intensity step|) at edges, never below p1; 0: constant P2."),
      number("stereo.outside_cost", closed(0, AQV_CENSUS_BITS), "Matching cost of a disparity whose right pixel is outside the image."),
      number("stereo.uniqueness", closed(0, 99), "Percent: no disparity where another, not adjacent, costs less than (100 + this)% of the best."),
      number("stereo.lr_max_diff", closed(-1, AQV_STEREO_MAX_DISPARITIES), "Left-right check tolerance (whole px); -1: off."),
      other("stereo.subpixel", "Parabola fit of the costs around the winner (1/16 px)."),
      number("stereo.speckle_size", at_least(0), "Regions of similar disparity with at most this many pixels are removed; 0: off."),
      number("stereo.speckle_range", closed(0, AQV_STEREO_MAX_DISPARITIES), "Largest disparity step inside one such region (px)."),
      number("stereo.every", at_least(1),
             "aquavis run with a stereo source: match every n-th frame (ranges and altitude on those lines only)."),
      list("stereo.altimeter_region", closed(0, 1), 4,
           "aquavis run with a stereo source: the visual altimeter's region, x, y, w, h as fractions of the frame; its "
           "median depth is the altitude. The default, the central half of the bottom quarter, is where a forward-looking camera "
           "tilted down sees the seabed, clear of the target that usually sits near the centre and of the left "
           "border, which has no match in the right image; for a down-looking camera use the centre."),
  };
  return specs;
}

const ParamSpec& param_spec(std::string_view path) {
  const auto& specs = param_specs();
  const auto it = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.path == path; });
  if (it == specs.end()) throw std::logic_error("no parameter spec for '" + std::string(path) + "'");
  return *it;
}

const ParamRange& param_range(std::string_view path) {
  const ParamSpec& spec = param_spec(path);
  if (!spec.range) throw std::logic_error("'" + std::string(path) + "' is not a number key");
  return *spec.range;
}

void check_param_range(std::string_view stage, double value, std::string_view key, std::string_view name, std::string_view note) {
  const ParamRange& r = param_range(key);
  if (r.contains(value)) return;
  std::string what(stage);
  what.append(": ").append(name).append(" must be ").append(r.requirement()).append(note);
  throw Error(ErrorKind::invalid_argument, what);
}

}  // namespace aquavis
