// The YAML configuration (aquavis/config.hpp): the dump loads back to the same parameters, every key
// reaches its own field, and bad files fail naming the file, the line and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"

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
  std::vector<std::string> candidates{"3", "0.5", "2", "7", "0.25", "1", "0", "150", "-0.5", "0.9", "true", "false", "ede", "7,9"};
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
  EXPECT_EQ(config_value(defaults, "track.kalman.model"), "imm");
  EXPECT_EQ(config_value(defaults, "enhance.msrcr.sigmas"), "[5, 24, 48]");
  EXPECT_EQ(config_choices("track.tracker"), (std::vector<std::string>{"fct", "siam"}));
  EXPECT_EQ(config_choices("track.kalman.model").size(), 4u);
  EXPECT_TRUE(config_choices("wake.frames").empty());
}

}  // namespace
}  // namespace aquavis
