// The YAML configuration (aquavis/config.hpp): the dump loads back to the same parameters, every key
// reaches its own field, and bad files fail naming the file, the line and the key. The ranges that the
// dump shows are the ones validate() enforces (aquavis/param_ranges.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"

namespace aquavis {
namespace {

// The message of the Error that `f` throws (fails the test when it throws none, or another kind).
template <class F>
std::string error_of(F&& f, ErrorKind kind = ErrorKind::invalid_argument) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Config, TheDumpOfTheDefaultsLoadsBackToTheDefaults) {
  const std::string dump = dump_config();
  const PipelineParams defaults;
  EXPECT_EQ(parse_config(dump, "dump"), defaults);
  EXPECT_EQ(dump, dump_config(defaults));
}

TEST(Config, EveryKeyHasACommentWithItsRangeAbove) {
  const std::string dump = dump_config();
  std::istringstream in(dump);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  for (const auto& key : config_keys()) {
    const std::string name = key.path.substr(key.path.rfind('.') + 1);
    const std::size_t depth = std::size_t(std::count(key.path.begin(), key.path.end(), '.'));
    const std::string prefix = std::string(2 * depth, ' ') + name + ": ";
    bool found = false;
    for (std::size_t i = 1; i < lines.size(); ++i)
      if (lines[i].rfind(prefix, 0) == 0 && contains(lines[i - 1], "Range: " + key.range)) found = true;
    EXPECT_TRUE(found) << key.path << " has no line '" << prefix << "' under a comment with 'Range: " << key.range << "'";
    EXPECT_FALSE(key.help.empty()) << key.path;
  }
}

// For each key, the first candidate value that the key accepts, that changes the parameters and that
// keeps them valid as a whole.
std::optional<PipelineParams> changed(const ConfigKeyInfo& key) {
  std::vector<std::string> candidates{"3",    "4",     "0.5", "2",   "7",          "0.25", "1",   "0", "150", "300", "-0.5",
                                      "0.9",  "true",  "false", "ede", "7,9", "0,0.5,1,0.5"};
  for (const auto& c : config_choices(key.path)) candidates.push_back(c);
  const PipelineParams defaults;
  for (const auto& c : candidates) {
    PipelineParams p;
    try {
      set_config_value(p, key.path, c, "test");
      if (p == defaults) continue;
      validate(p);
    } catch (const Error&) {
      continue;
    }
    return p;
  }
  return std::nullopt;
}

TEST(Config, EveryKeyReachesItsOwnFieldAndRoundTrips) {
  const PipelineParams defaults;
  const auto keys = config_keys();
  std::set<std::string> paths;
  for (const auto& key : keys) {
    EXPECT_TRUE(paths.insert(key.path).second) << key.path << " is in the table twice";
    const auto p = changed(key);
    ASSERT_TRUE(p) << key.path << ": no candidate value changed the parameters";
    for (const auto& other : keys) {  // no two keys share a field
      if (other.path == key.path) continue;
      EXPECT_EQ(config_value(*p, other.path), config_value(defaults, other.path)) << "setting " << key.path << " changed " << other.path;
    }
    EXPECT_EQ(parse_config(dump_config(*p), "dump"), *p) << key.path << " = " << config_value(*p, key.path);
    EXPECT_TRUE(contains(dump_config(*p), "Default: " + config_value(defaults, key.path))) << key.path;
  }
  EXPECT_GE(keys.size(), 50u) << "every parameter of every stage";
}

TEST(Params, EveryKeyTakesItsRangeAndHelpFromItsSpec) {
  std::set<std::string> keys;
  for (const auto& key : config_keys()) {
    keys.insert(key.path);
    const ParamSpec& spec = param_spec(key.path);
    EXPECT_EQ(key.help, spec.help) << key.path;
    if (spec.range && spec.max_items == 0) { EXPECT_EQ(key.range, spec.range->text()) << key.path; }
    if (spec.range && spec.max_items > 0) { EXPECT_TRUE(contains(key.range, "each " + spec.range->text())) << key.path; }
    if (!spec.values.empty()) { EXPECT_EQ(key.range, spec.values) << key.path; }
    EXPECT_EQ(config_key(key.path).range, key.range) << key.path;
  }
  for (const auto& spec : param_specs()) {  // no spec without its key or the section of some key
    const bool section = std::any_of(keys.begin(), keys.end(), [&](const std::string& k) { return k.rfind(spec.path + ".", 0) == 0; });
    EXPECT_TRUE(keys.count(spec.path) || (section && !spec.range)) << spec.path << " is a spec of no key";
    EXPECT_FALSE(spec.help.empty()) << spec.path;
  }
  EXPECT_EQ(param_range("detect.background.components").text(), "[3, 5]");  // AQV_GMM_MAX_COMPONENTS
  EXPECT_THROW(param_spec("detect.background.nope"), std::logic_error);
  EXPECT_THROW(param_range("track.tracker"), std::logic_error);
}

// How the bounds test reaches a number key's field without the reader's range check, and the field's
// next value towards another (the next float or double, or the next integer).
struct Field {
  std::function<void(PipelineParams&, double)> set;
  std::function<double(double from, double to)> next;
  std::function<bool(double)> representable;
  std::function<void(PipelineParams&)> partner;  // keeps the fields that the key is checked against out of the way
};

template <class Get>
Field field(Get get, std::function<void(PipelineParams&)> partner = nullptr) {
  using T = std::remove_cvref_t<decltype(get(std::declval<PipelineParams&>()))>;
  Field f;
  f.set = [get](PipelineParams& p, double v) { get(p) = static_cast<T>(v); };
  f.next = [](double from, double to) {
    if constexpr (std::is_integral_v<T>) return to > from ? from + 1 : from - 1;
    else return double(std::nextafter(static_cast<T>(from), static_cast<T>(to)));
  };
  f.representable = [](double v) {
    if constexpr (std::is_integral_v<T>) return v >= double(std::numeric_limits<T>::min()) && v <= double(std::numeric_limits<T>::max());
    else return true;
  };
  f.partner = std::move(partner);
  return f;
}

#define AQV_TEST_FIELD(member, ...) field([](PipelineParams& p) -> auto& { return p.member; } __VA_OPT__(, ) __VA_ARGS__)

// Every number key of the table (the bounds test fails on one that is missing here).
const std::map<std::string, Field>& number_fields() {
  static const std::map<std::string, Field> fields{
      {"enhance.msrcr.low_clip_percent", AQV_TEST_FIELD(msrcr.low_clip_percent, [](PipelineParams& p) { p.msrcr.high_clip_percent = 0; })},
      {"enhance.msrcr.high_clip_percent", AQV_TEST_FIELD(msrcr.high_clip_percent, [](PipelineParams& p) { p.msrcr.low_clip_percent = 0; })},
      {"enhance.msrcr.alpha", AQV_TEST_FIELD(msrcr.alpha)},
      {"enhance.msrcr.gain", AQV_TEST_FIELD(msrcr.gain)},
      {"enhance.msrcr.offset", AQV_TEST_FIELD(msrcr.offset)},
      {"enhance.msrcr.sigma_reference_width", AQV_TEST_FIELD(msrcr.sigma_reference_width)},
      {"enhance.msrcr.box_passes", AQV_TEST_FIELD(msrcr.box_passes)},
      {"detect.every", AQV_TEST_FIELD(detect_every)},
      {"detect.downscale", AQV_TEST_FIELD(detect.downscale)},
      {"detect.global_change_fraction", AQV_TEST_FIELD(detect.global_change_fraction)},
      {"detect.background.components", AQV_TEST_FIELD(detect.background.components)},
      {"detect.background.match_sigmas", AQV_TEST_FIELD(detect.background.match_sigmas)},
      {"detect.background.background_ratio", AQV_TEST_FIELD(detect.background.background_ratio)},
      {"detect.background.history", AQV_TEST_FIELD(detect.background.history)},
      {"detect.background.learning_rate", AQV_TEST_FIELD(detect.background.learning_rate)},
      {"detect.background.initial_sigma",
       AQV_TEST_FIELD(detect.background.initial_sigma, [](PipelineParams& p) { p.detect.background.min_sigma = p.detect.background.initial_sigma; })},
      {"detect.background.min_sigma", AQV_TEST_FIELD(detect.background.min_sigma, [](PipelineParams& p) { p.detect.background.initial_sigma = 255; })},
      {"detect.background.initial_weight", AQV_TEST_FIELD(detect.background.initial_weight)},
      {"detect.background.foreground_rate_factor", AQV_TEST_FIELD(detect.background.foreground_rate_factor)},
      {"detect.background.shadow_tau", AQV_TEST_FIELD(detect.background.shadow_tau)},
      {"detect.regions.min_area", AQV_TEST_FIELD(detect.regions.min_area)},
      {"wake.frames", AQV_TEST_FIELD(wake_frames)},
      {"wake.area", AQV_TEST_FIELD(wake_area)},
      {"track.verify_frames", AQV_TEST_FIELD(verify_frames)},
      {"track.fct.features", AQV_TEST_FIELD(track.features)},
      {"track.fct.min_rects", AQV_TEST_FIELD(track.min_rects, [](PipelineParams& p) { p.track.max_rects = std::max(p.track.max_rects, p.track.min_rects); })},
      {"track.fct.max_rects", AQV_TEST_FIELD(track.max_rects, [](PipelineParams& p) { p.track.min_rects = std::min(p.track.min_rects, p.track.max_rects); })},
      {"track.fct.seed", AQV_TEST_FIELD(track.seed)},
      {"stereo.min_disparity", AQV_TEST_FIELD(stereo.min_disparity)},
      {"stereo.num_disparities", AQV_TEST_FIELD(stereo.num_disparities)},
      {"stereo.paths", AQV_TEST_FIELD(stereo.paths)},
      {"stereo.p1", AQV_TEST_FIELD(stereo.p1, [](PipelineParams& p) { p.stereo.p2 = std::max(p.stereo.p2, p.stereo.p1); })},
      {"stereo.p2", AQV_TEST_FIELD(stereo.p2, [](PipelineParams& p) { p.stereo.p1 = std::min(p.stereo.p1, p.stereo.p2); })},
      {"stereo.p2_gradient", AQV_TEST_FIELD(stereo.p2_gradient)},
      {"stereo.outside_cost", AQV_TEST_FIELD(stereo.outside_cost)},
      {"stereo.uniqueness", AQV_TEST_FIELD(stereo.uniqueness)},
      {"stereo.lr_max_diff", AQV_TEST_FIELD(stereo.lr_max_diff)},
      {"stereo.speckle_size", AQV_TEST_FIELD(stereo.speckle_size)},
      {"stereo.speckle_range", AQV_TEST_FIELD(stereo.speckle_range)},
      {"track.fct.positive_radius", AQV_TEST_FIELD(track.positive_radius)},
      {"track.fct.negative_inner", AQV_TEST_FIELD(track.negative_inner)},
      {"track.fct.negative_outer", AQV_TEST_FIELD(track.negative_outer, [](PipelineParams& p) { p.track.negative_inner = 0; })},
      {"track.fct.max_negatives", AQV_TEST_FIELD(track.max_negatives)},
      {"track.fct.learning_rate", AQV_TEST_FIELD(track.learning_rate)},
      {"track.fct.coarse_radius", AQV_TEST_FIELD(track.coarse_radius)},
      {"track.fct.coarse_step", AQV_TEST_FIELD(track.coarse_step)},
      {"track.fct.fine_radius", AQV_TEST_FIELD(track.fine_radius)},
      {"track.fct.fine_step", AQV_TEST_FIELD(track.fine_step)},
      {"track.fct.min_sigma", AQV_TEST_FIELD(track.min_sigma)},
      {"track.siam.exemplar_cells", AQV_TEST_FIELD(siam.exemplar_cells, [](PipelineParams& p) { p.siam.search_cells = 64; })},
      {"track.siam.search_cells", AQV_TEST_FIELD(siam.search_cells, [](PipelineParams& p) { p.siam.exemplar_cells = 4; })},
      {"track.siam.context", AQV_TEST_FIELD(siam.context)},
      {"track.siam.background_offset", AQV_TEST_FIELD(siam.background_offset)},
      {"track.siam.mask_margin", AQV_TEST_FIELD(siam.mask_margin)},
      {"track.siam.penalty_k", AQV_TEST_FIELD(siam.penalty_k)},
      {"track.siam.window_influence", AQV_TEST_FIELD(siam.window_influence)},
      {"track.siam.size_rate", AQV_TEST_FIELD(siam.size_rate)},
      {"track.siam.max_shift", AQV_TEST_FIELD(siam.max_shift)},
      {"track.siam.max_scale_step", AQV_TEST_FIELD(siam.max_scale_step)},
      {"track.siam.nms_iou", AQV_TEST_FIELD(siam.nms_iou)},
      {"track.siam.nms_candidates", AQV_TEST_FIELD(siam.nms_candidates)},
      {"track.siam.refresh_rate", AQV_TEST_FIELD(siam.refresh_rate)},
      {"track.siam.refresh_interval", AQV_TEST_FIELD(siam.refresh_interval)},
      {"track.siam.refresh_score", AQV_TEST_FIELD(siam.refresh_score)},
      {"track.siam.distractor_ratio", AQV_TEST_FIELD(siam.distractor_ratio)},
      {"track.siam.min_score", AQV_TEST_FIELD(siam.min_score)},
      {"track.nano.context", AQV_TEST_FIELD(nano.context)},
      {"track.nano.window_influence", AQV_TEST_FIELD(nano.window_influence)},
      {"track.nano.penalty_k", AQV_TEST_FIELD(nano.penalty_k)},
      {"track.nano.size_rate", AQV_TEST_FIELD(nano.size_rate)},
      {"track.nano.min_size", AQV_TEST_FIELD(nano.min_size)},
      {"track.nano.min_score", AQV_TEST_FIELD(nano.min_score)},
      {"track.kalman.process_noise", AQV_TEST_FIELD(track.process_noise)},
      {"track.kalman.measurement_noise", AQV_TEST_FIELD(track.measurement_noise)},
      {"track.kalman.still_step_rate", AQV_TEST_FIELD(track.still_step_rate)},
      {"track.kalman.gate", AQV_TEST_FIELD(track.innovation_gate)},
      {"track.state.min_confidence", AQV_TEST_FIELD(track.min_confidence)},
      {"track.state.confidence_memory", AQV_TEST_FIELD(track.confidence_memory)},
      {"track.state.max_predicted", AQV_TEST_FIELD(track.max_predicted)},
      {"guidance.size_setpoint", AQV_TEST_FIELD(guidance.size_setpoint)},
      {"guidance.dead_band", AQV_TEST_FIELD(guidance.dead_band)},
      {"guidance.range_setpoint", AQV_TEST_FIELD(guidance.range_setpoint)},
      {"stereo.every", AQV_TEST_FIELD(stereo_every)},
  };
  return fields;
}

#undef AQV_TEST_FIELD

// validate()'s message for the parameters with `key` set to `v`; nullopt when they are valid.
std::optional<std::string> rejection(const std::string& key, const Field& f, double v) {
  PipelineParams p;
  if (key.rfind("track.siam.", 0) == 0) p.tracker = TrackerKind::siam;  // the siam tracker is validated when chosen
  if (key.rfind("track.nano.", 0) == 0) p.tracker = TrackerKind::nano;  // as the nano tracker
  f.set(p, v);
  if (f.partner) f.partner(p);
  try {
    validate(p);
  } catch (const Error& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

TEST(Params, ValidateEnforcesEveryNumberKeysRangeAtItsBounds) {
  std::size_t bounds = 0;
  for (const auto& key : config_keys()) {
    const ParamSpec& spec = param_spec(key.path);
    if (!spec.range || spec.max_items > 0) continue;
    const auto it = number_fields().find(key.path);
    if (it == number_fields().end()) {
      ADD_FAILURE() << key.path << " is not tested";
      continue;
    }
    const Field& f = it->second;
    const ParamRange& r = *spec.range;
    struct Bound {
      double at, inside;
      bool open;
    };
    std::vector<Bound> ends;
    if (std::isfinite(r.lo)) ends.push_back({r.lo, r.hi, r.lo_open});
    if (std::isfinite(r.hi)) ends.push_back({r.hi, r.lo, r.hi_open});
    for (const auto& b : ends) {
      ++bounds;
      const double outside = b.open ? b.at : f.next(b.at, b.at + (b.at - b.inside));
      const double in = b.open ? f.next(b.at, b.inside) : b.at;
      EXPECT_EQ(rejection(key.path, f, in), std::nullopt) << key.path << " = " << in << " is in " << r.text();
      if (!f.representable(outside)) continue;  // the field's type is the range ([0, 4294967295] for a uint32)
      const auto why = rejection(key.path, f, outside);
      ASSERT_TRUE(why) << key.path << " = " << outside << " is outside " << r.text() << " but valid";
      EXPECT_TRUE(contains(*why, r.text())) << key.path << ": " << *why;
    }
  }
  EXPECT_GE(bounds, 60u);
}

// The siam tracker's checks: each field against its key's range, in the table's words, and the rule
// between two fields by hand.
TEST(Params, TheSiamTrackersMessagesUseTheTablesRanges) {
  auto siam_error = [](const std::function<void(SiamParams&)>& change) {
    SiamParams p;
    change(p);
    return error_of([&] { validate(p); });
  };
  EXPECT_EQ(siam_error([](SiamParams& p) { p.mask_margin = -1; }), "siam tracker: mask_margin must be >= 0");
  EXPECT_EQ(siam_error([](SiamParams& p) { p.distractor_ratio = -0.5; }), "siam tracker: distractor_ratio must be >= 0");
  EXPECT_EQ(siam_error([](SiamParams& p) { p.exemplar_cells = 3; }),
            "siam tracker: exemplar_cells must be " + param_range("track.siam.exemplar_cells").requirement());
  EXPECT_EQ(siam_error([](SiamParams& p) { p.search_cells = 65; }), "siam tracker: search_cells must be in [5, 64]");
  EXPECT_EQ(siam_error([](SiamParams& p) { p.search_cells = p.exemplar_cells; }), "siam tracker: search_cells must be > exemplar_cells");
  EXPECT_EQ(siam_error([](SiamParams& p) { p.anchor_ratios = {1, 0}; }), "siam tracker: anchor_ratios must be > 0");
  EXPECT_EQ(siam_error([](SiamParams& p) { p.anchor_ratios.assign(13, 1.0); }), "siam tracker: anchor_ratios must hold 1..12 ratios");
  SiamParams edge;
  edge.mask_margin = 0;
  edge.distractor_ratio = 0;
  EXPECT_NO_THROW(validate(edge));
}

TEST(Config, NumbersWithoutAShortDecimalFormRoundTripExactly) {
  PipelineParams p;
  p.track.process_noise = 0.1 + 0.2;  // 0.30000000000000004
  p.msrcr.alpha = 100.0f / 3.0f;
  p.msrcr.sigmas = {1.1f, 2.0f / 3.0f, 1234.5678f};
  p.detect.background.learning_rate = -1e-7f;
  p.guidance.dead_band = 1.0 / 7.0;
  p.track.seed = 4294967295u;
  p.wake_area = 123456789012;
  const PipelineParams back = parse_config(dump_config(p), "dump");
  EXPECT_EQ(back, p);
  EXPECT_EQ(back.track.process_noise, 0.1 + 0.2);
}

TEST(Config, AFileSetsOnlyItsKeysOverTheBase) {
  PipelineParams base;
  base.wake_frames = 9;
  const PipelineParams p = parse_config("track:\n  kalman:\n    model: ca\n    process_noise: 0.5\nenhance: {enabled: false}\n", "f.yaml", base);
  EXPECT_EQ(p.track.kalman, KalmanModel::constant_acceleration);
  EXPECT_EQ(p.track.process_noise, 0.5);
  EXPECT_FALSE(p.enhance);
  EXPECT_EQ(p.wake_frames, 9);  // from the base
  EXPECT_EQ(p.track.features, base.track.features);
  EXPECT_EQ(parse_config("", "empty.yaml", base), base);
  EXPECT_EQ(parse_config("# only a comment\n", "c.yaml", base), base);
  EXPECT_EQ(parse_config("detect:\n", "s.yaml", base), base);  // an empty section
  EXPECT_EQ(parse_config("track:\n  kalman:\n    model: \"off\"\n", "q.yaml").track.kalman, KalmanModel::off);
}

TEST(Config, AnUnknownKeyNamesTheFileTheLineAndTheKnownKeys) {
  const std::string m = error_of([] { parse_config("track:\n  kalman:\n    proces_noise: 1\n", "my.yaml"); });
  EXPECT_TRUE(contains(m, "my.yaml:3")) << m;
  EXPECT_TRUE(contains(m, "track.kalman.proces_noise")) << m;
  EXPECT_TRUE(contains(m, "unknown key")) << m;
  EXPECT_TRUE(contains(m, "process_noise")) << m;  // what was meant is among the known keys
  const std::string top = error_of([] { parse_config("trak:\n  verify_frames: 1\n", "t.yaml"); });
  EXPECT_TRUE(contains(top, "t.yaml:1: trak: unknown key")) << top;
}

TEST(Config, BadValuesNameTheKeyAndWhatIsWrong) {
  struct Case {
    std::string yaml, expected;
  };
  const std::vector<Case> cases{
      {"track:\n  kalman:\n    process_noise: -1\n", "b.yaml:3: track.kalman.process_noise: -1 is out of range (must be > 0)"},
      {"detect:\n  background:\n    components: 2.5\n", "detect.background.components: expected an integer, got '2.5'"},
      {"detect:\n  background:\n    components: 9\n", "detect.background.components: 9 is out of range (must be in [3, 5])"},
      {"enhance:\n  enabled: maybe\n", "enhance.enabled: expected true or false, got 'maybe'"},
      {"detect:\n  background:\n    shadows: maybe\n", "detect.background.shadows: expected true or false, got 'maybe'"},
      {"detect:\n  background:\n    shadow_tau: 1\n", "detect.background.shadow_tau: 1 is out of range (must be in (0, 1))"},
      {"detect:\n  background:\n    shadow_tau: 0\n", "detect.background.shadow_tau: 0 is out of range (must be in (0, 1))"},
      {"detect:\n  background:\n    shadow_label: 255\n", "detect.background.shadow_label: '255' is not one of 0 | 127"},
      {"enhance:\n  msrcr:\n    sigmas: [5, 0]\n", "enhance.msrcr.sigmas: 0 is out of range"},
      {"enhance:\n  msrcr:\n    sigmas: [1, 2, 3, 4, 5, 6, 7, 8, 9]\n", "enhance.msrcr.sigmas: takes 1 to 8 values, got 9"},
      {"enhance:\n  msrcr:\n    sigmas: [[1]]\n", "enhance.msrcr.sigmas: expected a list of plain values"},
      {"track:\n  tracker: kcf\n", "track.tracker: 'kcf' is not one of fct | siam"},
      {"track:\n  kalman:\n    model: fast\n", "track.kalman.model: 'fast' is not one of cv | ca | imm | off"},
      {"wake:\n  frames: [1, 2]\n", "wake.frames: expected one value, got a list"},
      {"wake:\n  frames:\n", "wake.frames: has no value"},
      {"wake:\n  frames: {a: 1}\n", "wake.frames: expected a value, got a map of keys"},
      {"wake:\n  area: 99999999999999999999\n", "wake.area: 99999999999999999999 is out of range"},
      {"track:\n  verify_frames: 3000000000\n", "track.verify_frames: 3000000000 is out of range"},
      {"track:\n  fct:\n    seed: -1\n", "track.fct.seed: -1 is out of range (must be in [0, 4294967295])"},
      {"guidance:\n  dead_band: .nan\n", "guidance.dead_band: '.nan' is not a finite number"},
      {"guidance:\n  dead_band: 1e400\n", "guidance.dead_band: '1e400' is not a finite number"},
      {"guidance:\n  dead_band: 0.1x\n", "guidance.dead_band: expected a number, got '0.1x'"},
      {"detect:\n  regions:\n    morphology: eox\n", "detect.regions.morphology: morphology: 'eox'"},
      {"detect: 3\n", "detect: is a section; expected its keys"},
      {"wake:\n  frames: 2\n  frames: 3\n", "wake.frames: set twice"},
      {"- 1\n- 2\n", "b.yaml: expected a map of keys"},
      {"track: [1\n", "b.yaml:2:1: not valid YAML"},
      {"stereo:\n  altimeter_region: [0.25, 0.75, 0.5]\n", "stereo.altimeter_region: takes 4 values, got 3"},
      {"stereo:\n  altimeter_region: [0.25, 0.75, 0.5, 1.5]\n", "stereo.altimeter_region: 1.5 is out of range (must be in [0, 1])"},
      {"stereo:\n  altimeter_region: [0.5, 0.75, 0.75, 0.25]\n", "b.yaml: pipeline: altimeter_region (x, y, w, h) must have w, h > 0 and lie inside"},
      {"stereo:\n  altimeter_region: [0.5, 0.75, 0, 0.25]\n", "must have w, h > 0"},
      {"stereo:\n  every: 0\n", "stereo.every: 0 is out of range (must be >= 1)"},
      {"guidance:\n  range_setpoint: -1\n", "guidance.range_setpoint: -1 is out of range (must be >= 0)"},
  };
  for (const auto& c : cases) {
    const std::string m = error_of([&] { parse_config(c.yaml, "b.yaml"); });
    EXPECT_TRUE(contains(m, c.expected)) << "yaml:\n" << c.yaml << "message: " << m << "\nexpected: " << c.expected;
  }
}

TEST(Config, ParametersThatDisagreeNameTheFile) {
  const std::string m = error_of([] { parse_config("track:\n  fct: {min_rects: 4, max_rects: 3}\n", "x.yaml"); });
  EXPECT_TRUE(contains(m, "x.yaml: FCT: rectangles per feature")) << m;
  const std::string b = error_of([] { parse_config("enhance:\n  msrcr: {low_clip_percent: 60, high_clip_percent: 50}\n", "y.yaml"); });
  EXPECT_TRUE(contains(b, "y.yaml: MSRCR")) << b;
}

TEST(Config, FilesThatCannotBeReadAreIoErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("aquavis_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(contains(error_of([&] { load_config(dir / "missing.yaml"); }, ErrorKind::io), "missing.yaml: no such file"));
  EXPECT_TRUE(contains(error_of([&] { load_config(dir); }, ErrorKind::io), "not a file"));
  std::ofstream(dir / "ok.yaml") << "wake:\n  frames: 5\n";
  EXPECT_EQ(load_config(dir / "ok.yaml").wake_frames, 5);
  std::ofstream(dir / "bad.yaml") << "wake:\n  frames: 0\n";
  EXPECT_TRUE(contains(error_of([&] { load_config(dir / "bad.yaml"); }), (dir / "bad.yaml").string() + ":2: wake.frames"));
  std::filesystem::remove_all(dir);
}

TEST(Config, AFileOverTheSizeLimitIsRefusedBeforeParsing) {
  // Issue 18: a 50 MB YAML list took 3.9 GB and 21 s to reject. Just over the limit is refused, naming
  // the file, its size and the limit; just under it is parsed (and this list is then a wrong value).
  const auto dir = std::filesystem::temp_directory_path() / ("aquavis_config_cap_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write_list = [&](const std::filesystem::path& file, std::size_t bytes) {  // exactly `bytes` long
    std::string text = "enhance:\n  msrcr:\n    sigmas: [";
    while (text.size() + 4 <= bytes) text += "1,";
    text += "1]";
    text.append(bytes - text.size(), ' ');
    std::ofstream(file, std::ios::binary) << text;
  };
  write_list(dir / "big.yaml", kMaxConfigFileBytes + 1);
  const std::string m = error_of([&] { load_config(dir / "big.yaml"); }, ErrorKind::io);
  EXPECT_TRUE(contains(m, (dir / "big.yaml").string())) << m;
  EXPECT_TRUE(contains(m, std::to_string(std::filesystem::file_size(dir / "big.yaml")) + " bytes")) << m;
  EXPECT_TRUE(contains(m, "1048576-byte (1 MiB) limit")) << m;
  write_list(dir / "under.yaml", kMaxConfigFileBytes);
  EXPECT_EQ(std::filesystem::file_size(dir / "under.yaml"), kMaxConfigFileBytes);
  EXPECT_TRUE(contains(error_of([&] { load_config(dir / "under.yaml"); }, ErrorKind::invalid_argument), "sigmas"));
  // The dump of every key is far under the limit.
  EXPECT_LT(dump_config().size(), kMaxConfigFileBytes / 32);
  std::filesystem::remove_all(dir);
}

TEST(Config, CommandLineValuesGoThroughTheSameTable) {
  PipelineParams p;
  set_config_value(p, "enhance.msrcr.sigmas", "3,9,27", "--sigmas");
  EXPECT_EQ(p.msrcr.sigmas, (std::vector<float>{3, 9, 27}));
  set_config_value(p, "detect.regions.morphology", "", "--morphology");
  EXPECT_EQ(p.detect.regions.morphology, "");
  set_config_value(p, "detect.target", "nearest-previous", "--target");
  EXPECT_EQ(p.detect.target, TargetRule::nearest_previous);
  set_config_value(p, "track.fct.features", "+50", "--features");
  EXPECT_EQ(p.track.features, 50);
  EXPECT_TRUE(contains(error_of([&] { set_config_value(p, "enhance.msrcr.sigmas", "5,x", "--sigmas"); }),
                       "--sigmas: enhance.msrcr.sigmas: expected a number, got 'x'"));
  EXPECT_TRUE(contains(error_of([&] { set_config_value(p, "wake.nope", "1", "--set"); }), "unknown configuration key 'wake.nope'"));
  EXPECT_TRUE(contains(error_of([&] { set_config_value(p, "track", "1", "--set"); }), "unknown configuration key 'track'"));
  const PipelineParams defaults;
  EXPECT_EQ(config_value(defaults, "track.kalman.model"), "\"off\"");  // quoted: a bare off is a YAML boolean
  EXPECT_EQ(config_value(defaults, "enhance.msrcr.sigmas"), "[5, 24, 48]");
  EXPECT_EQ(config_choices("track.tracker"), (std::vector<std::string>{"fct", "siam", "nano"}));
  EXPECT_EQ(config_choices("track.kalman.model").size(), 4u);
  EXPECT_TRUE(config_choices("wake.frames").empty());
}

}  // namespace
}  // namespace aquavis
