// The one table of configuration keys (aquavis/config.hpp), and its YAML reader and writer. A key is its
// dotted path, how to reach its field in PipelineParams, and for a key of named values its names; its
// range and help come from its spec (aquavis/param_ranges.hpp, which validate() checks against too).
// The reader, the dump, the command line's overrides and help, and the docs' key list are all made from it.
#include "aquavis/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>

#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"

namespace aquavis {
namespace {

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

const std::string& scalar(const Value& v) {
  if (v.list) throw BadValue{"expected one value, got a list"};
  return v.items.front();
}

// Integers are read as 64-bit, then checked against the key's range and the field's type.
template <class T>
T parse_number(const std::string& text, const ParamRange& range) {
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

// A YAML double-quoted scalar. Control characters are escaped: a raw line break inside the quotes reads
// back as a space (YAML folds it), so a path holding one did not survive config --dump (found by
// fuzz_config_yaml, corpus/config_yaml/finding-newline-in-a-text-value).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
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

// The builders take a key's help and range from its spec (param_ranges.cpp); the table below adds how to
// reach its field and, for keys of named values, the names.
Key section(std::string path) {
  std::string help = param_spec(path).help;
  return Key{std::move(path), std::move(help), "", {}, false, nullptr, nullptr};
}

template <class Get>
Key number(std::string path, Get get) {
  using T = FieldOf<Get>;
  const ParamRange range = param_range(path);
  Key k{path, param_spec(path).help, range.text(), {}, false, nullptr, nullptr};
  k.set = [get, range](PipelineParams& p, const Value& v) { get(p) = parse_number<T>(scalar(v), range); };
  k.get = [get](const PipelineParams& p) { return number_text(get(p)); };
  return k;
}

template <class Get>
Key flag(std::string path, Get get) {
  Key k{path, param_spec(path).help, "true | false", {}, false, nullptr, nullptr};
  k.set = [get](PipelineParams& p, const Value& v) { get(p) = parse_bool(scalar(v)); };
  k.get = [get](const PipelineParams& p) { return number_text(bool(get(p))); };
  return k;
}

template <class Get, class E = FieldOf<Get>>
Key named(std::string path, Get get, std::vector<std::pair<std::string, E>> names) {
  Key k{path, param_spec(path).help, "", {}, false, nullptr, nullptr};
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
Key text(std::string path, Get get, void (*check)(std::string_view)) {
  const ParamSpec& spec = param_spec(path);
  Key k{path, spec.help, spec.values, {}, false, nullptr, nullptr};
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

template <class T>
struct FixedSize : std::false_type {};
template <class T, std::size_t N>
struct FixedSize<std::array<T, N>> : std::true_type {};

// A list key: a std::vector field takes 1 to the spec's max_items values, a std::array field exactly its size.
template <class Get>
Key number_list(std::string path, Get get) {
  using Field = FieldOf<Get>;
  using T = typename Field::value_type;
  const ParamSpec& spec = param_spec(path);
  const ParamRange item = param_range(path);
  const std::size_t max_items = spec.max_items;
  const std::size_t min_items = FixedSize<Field>::value ? max_items : 1;
  const std::string count = min_items == max_items ? std::to_string(max_items) : "1 to " + std::to_string(max_items);
  Key k{path, spec.help, count + " values, each " + item.text(), {}, true, nullptr, nullptr};
  // An init-capture: in the std::vector instantiation min_items is a constant, which Clang warns about capturing.
  k.set = [get, item, min_count = min_items, max_items, count](PipelineParams& p, const Value& v) {
    if (v.items.size() < min_count || v.items.size() > max_items)
      throw BadValue{"takes " + count + " values, got " + std::to_string(v.items.size())};
    std::vector<T> out;
    for (const auto& s : v.items) out.push_back(parse_number<T>(s, item));
    if constexpr (FixedSize<Field>::value) {
      std::copy(out.begin(), out.end(), get(p).begin());
    } else {
      get(p) = out;
    }
  };
  k.get = [get](const PipelineParams& p) {
    std::string out = "[";
    for (const auto& x : get(p)) out += (out.size() > 1 ? ", " : "") + number_text(x);
    return out + "]";
  };
  return k;
}

#define AQV_FIELD(member) [](auto& p) -> auto& { return p.member; }

// The table: each key's field and kind (ranges and help: param_ranges.cpp). Sections come before their
// keys; the dump keeps this order. DetectorParams::download_mask
// is not a key: the outputs decide it (the command line sets it when masks are written).
const std::vector<Key>& table() {
  static const std::vector<Key> keys{
      section("enhance"),
      flag("enhance.enabled", AQV_FIELD(enhance)),
      section("enhance.msrcr"),
      number_list("enhance.msrcr.sigmas", AQV_FIELD(msrcr.sigmas)),
      number("enhance.msrcr.low_clip_percent", AQV_FIELD(msrcr.low_clip_percent)),
      number("enhance.msrcr.high_clip_percent", AQV_FIELD(msrcr.high_clip_percent)),
      number("enhance.msrcr.alpha", AQV_FIELD(msrcr.alpha)),
      named("enhance.msrcr.output", AQV_FIELD(msrcr.output), {{"balance", MsrcrOutput::balance}, {"gain", MsrcrOutput::gain_offset}}),
      number("enhance.msrcr.gain", AQV_FIELD(msrcr.gain)),
      number("enhance.msrcr.offset", AQV_FIELD(msrcr.offset)),
      flag("enhance.msrcr.gray", AQV_FIELD(msrcr.gray)),
      number("enhance.msrcr.sigma_reference_width", AQV_FIELD(msrcr.sigma_reference_width)),
      number("enhance.msrcr.box_passes", AQV_FIELD(msrcr.box_passes)),

      section("detect"),
      number("detect.every", AQV_FIELD(detect_every)),
      number("detect.downscale", AQV_FIELD(detect.downscale)),
      named("detect.target", AQV_FIELD(detect.target),
            {{"largest", TargetRule::largest}, {"nearest-center", TargetRule::nearest_center},
             {"nearest-previous", TargetRule::nearest_previous}}),
      number("detect.global_change_fraction", AQV_FIELD(detect.global_change_fraction)),
      section("detect.background"),
      named("detect.background.method", AQV_FIELD(detect.background.method),
            {{"gmm", BackgroundMethod::gmm}, {"gbm", BackgroundMethod::gbm}}),
      number("detect.background.components", AQV_FIELD(detect.background.components)),
      number("detect.background.match_sigmas", AQV_FIELD(detect.background.match_sigmas)),
      number("detect.background.background_ratio", AQV_FIELD(detect.background.background_ratio)),
      number("detect.background.history", AQV_FIELD(detect.background.history)),
      number("detect.background.learning_rate", AQV_FIELD(detect.background.learning_rate)),
      number("detect.background.initial_sigma", AQV_FIELD(detect.background.initial_sigma)),
      number("detect.background.min_sigma", AQV_FIELD(detect.background.min_sigma)),
      number("detect.background.initial_weight", AQV_FIELD(detect.background.initial_weight)),
      number("detect.background.foreground_rate_factor", AQV_FIELD(detect.background.foreground_rate_factor)),
      flag("detect.background.shadows", AQV_FIELD(detect.background.shadows)),
      number("detect.background.shadow_tau", AQV_FIELD(detect.background.shadow_tau)),
      named("detect.background.shadow_label", AQV_FIELD(detect.background.shadow_label), {{"0", 0}, {"127", 127}}),
      section("detect.regions"),
      text("detect.regions.morphology", AQV_FIELD(detect.regions.morphology), &check_morphology),
      number("detect.regions.min_area", AQV_FIELD(detect.regions.min_area)),
      flag("detect.regions.mask_min_area", AQV_FIELD(detect.regions.mask_min_area)),

      section("wake"),
      number("wake.frames", AQV_FIELD(wake_frames)),
      number("wake.area", AQV_FIELD(wake_area)),

      section("track"),
      named("track.tracker", AQV_FIELD(tracker), {{"fct", TrackerKind::fct}, {"siam", TrackerKind::siam}, {"nano", TrackerKind::nano}}),
      number("track.verify_frames", AQV_FIELD(verify_frames)),
      section("track.fct"),
      number("track.fct.features", AQV_FIELD(track.features)),
      number("track.fct.min_rects", AQV_FIELD(track.min_rects)),
      number("track.fct.max_rects", AQV_FIELD(track.max_rects)),
      number("track.fct.seed", AQV_FIELD(track.seed)),
      number("track.fct.positive_radius", AQV_FIELD(track.positive_radius)),
      number("track.fct.negative_inner", AQV_FIELD(track.negative_inner)),
      number("track.fct.negative_outer", AQV_FIELD(track.negative_outer)),
      number("track.fct.max_negatives", AQV_FIELD(track.max_negatives)),
      number("track.fct.learning_rate", AQV_FIELD(track.learning_rate)),
      number("track.fct.coarse_radius", AQV_FIELD(track.coarse_radius)),
      number("track.fct.coarse_step", AQV_FIELD(track.coarse_step)),
      number("track.fct.fine_radius", AQV_FIELD(track.fine_radius)),
      number("track.fct.fine_step", AQV_FIELD(track.fine_step)),
      number("track.fct.min_sigma", AQV_FIELD(track.min_sigma)),
      section("track.siam"),
      number("track.siam.exemplar_cells", AQV_FIELD(siam.exemplar_cells)),
      number("track.siam.search_cells", AQV_FIELD(siam.search_cells)),
      number("track.siam.context", AQV_FIELD(siam.context)),
      number_list("track.siam.anchor_ratios", AQV_FIELD(siam.anchor_ratios)),
      number("track.siam.background_offset", AQV_FIELD(siam.background_offset)),
      number("track.siam.mask_margin", AQV_FIELD(siam.mask_margin)),
      number("track.siam.penalty_k", AQV_FIELD(siam.penalty_k)),
      number("track.siam.window_influence", AQV_FIELD(siam.window_influence)),
      number("track.siam.size_rate", AQV_FIELD(siam.size_rate)),
      number("track.siam.max_shift", AQV_FIELD(siam.max_shift)),
      number("track.siam.max_scale_step", AQV_FIELD(siam.max_scale_step)),
      number("track.siam.nms_iou", AQV_FIELD(siam.nms_iou)),
      number("track.siam.nms_candidates", AQV_FIELD(siam.nms_candidates)),
      number("track.siam.refresh_rate", AQV_FIELD(siam.refresh_rate)),
      number("track.siam.refresh_interval", AQV_FIELD(siam.refresh_interval)),
      number("track.siam.refresh_score", AQV_FIELD(siam.refresh_score)),
      number("track.siam.distractor_ratio", AQV_FIELD(siam.distractor_ratio)),
      number("track.siam.min_score", AQV_FIELD(siam.min_score)),
      text("track.siam.backbone_onnx", AQV_FIELD(siam.backbone_onnx), &any_text),
      section("track.nano"),
      number("track.nano.context", AQV_FIELD(nano.context)),
      number("track.nano.window_influence", AQV_FIELD(nano.window_influence)),
      number("track.nano.penalty_k", AQV_FIELD(nano.penalty_k)),
      number("track.nano.size_rate", AQV_FIELD(nano.size_rate)),
      number("track.nano.min_size", AQV_FIELD(nano.min_size)),
      number("track.nano.min_score", AQV_FIELD(nano.min_score)),
      text("track.nano.model", AQV_FIELD(nano.model), &any_text),
      named("track.nano.engine", AQV_FIELD(nano.engine),
            {{"auto", NanoEngine::automatic}, {"opencv", NanoEngine::opencv}, {"aquavis", NanoEngine::aquavis}}),
      section("track.kalman"),
      named("track.kalman.model", AQV_FIELD(track.kalman),
            {{"cv", KalmanModel::constant_velocity}, {"ca", KalmanModel::constant_acceleration}, {"imm", KalmanModel::interacting},
             {"off", KalmanModel::off}}),
      number("track.kalman.process_noise", AQV_FIELD(track.process_noise)),
      number("track.kalman.measurement_noise", AQV_FIELD(track.measurement_noise)),
      number("track.kalman.still_step_rate", AQV_FIELD(track.still_step_rate)),
      number("track.kalman.gate", AQV_FIELD(track.innovation_gate)),
      section("track.state"),
      number("track.state.min_confidence", AQV_FIELD(track.min_confidence)),
      number("track.state.confidence_memory", AQV_FIELD(track.confidence_memory)),
      number("track.state.max_predicted", AQV_FIELD(track.max_predicted)),

      section("guidance"),
      number("guidance.size_setpoint", AQV_FIELD(guidance.size_setpoint)),
      number("guidance.dead_band", AQV_FIELD(guidance.dead_band)),
      number("guidance.range_setpoint", AQV_FIELD(guidance.range_setpoint)),

      section("stereo"),
      number("stereo.min_disparity", AQV_FIELD(stereo.min_disparity)),
      number("stereo.num_disparities", AQV_FIELD(stereo.num_disparities)),
      number("stereo.paths", AQV_FIELD(stereo.paths)),
      number("stereo.p1", AQV_FIELD(stereo.p1)),
      number("stereo.p2", AQV_FIELD(stereo.p2)),
      number("stereo.p2_gradient", AQV_FIELD(stereo.p2_gradient)),
      number("stereo.outside_cost", AQV_FIELD(stereo.outside_cost)),
      number("stereo.uniqueness", AQV_FIELD(stereo.uniqueness)),
      number("stereo.lr_max_diff", AQV_FIELD(stereo.lr_max_diff)),
      flag("stereo.subpixel", AQV_FIELD(stereo.subpixel)),
      number("stereo.speckle_size", AQV_FIELD(stereo.speckle_size)),
      number("stereo.speckle_range", AQV_FIELD(stereo.speckle_range)),
      number("stereo.every", AQV_FIELD(stereo_every)),
      number_list("stereo.altimeter_region", AQV_FIELD(altimeter_region)),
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

ConfigKeyInfo config_key(std::string_view key) {
  const Key& k = key_or_throw(key, "config_key");
  return {k.path, k.range, k.help};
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
  if (const auto size = std::filesystem::file_size(file, ec); !ec && size > kMaxConfigFileBytes)
    throw Error(ErrorKind::io, file.string() + ": " + std::to_string(size) + " bytes, over the " + std::to_string(kMaxConfigFileBytes) +
                                   "-byte (1 MiB) limit for configuration files");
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
