#include "fault_injection.hpp"

#include <array>
#include <cstdlib>
#include <mutex>
#include <vector>

#include "aquavis/error.hpp"

namespace aquavis::fault_injection {
namespace {

struct Rule {
  Point point;
  Effect effect;
  long at;     // the 1-based call it starts at
  bool once;   // transient: that call only
};

constexpr std::array<Point, 4> points{Point::alloc, Point::submit, Point::wait, Point::build};

struct State {
  std::mutex mutex;
  std::vector<Rule> rules;
  std::array<long, 4> counts{};
  long injected = 0;
};

State& state() {
  static State s;
  return s;
}

Rule parse_rule(std::string_view text) {
  const auto bad = [&](const std::string& why) {
    return Error(ErrorKind::invalid_argument, "AQUAVIS_INJECT_FAULT '" + std::string(text) + "': " + why +
                                                  " (expected POINT:EFFECT@N, POINT alloc|submit|wait|build, EFFECT "
                                                  "fail|timeout|fail-once|timeout-once)");
  };
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string_view::npos || at == std::string_view::npos || at < colon) throw bad("malformed");
  const std::string_view point = text.substr(0, colon), effect = text.substr(colon + 1, at - colon - 1);
  Rule r{};
  bool found = false;
  for (Point p : points)
    if (point == to_string(p)) r.point = p, found = true;
  if (!found) throw bad("unknown point '" + std::string(point) + "'");
  if (effect == "fail" || effect == "fail-once") r.effect = Effect::fail;
  else if (effect == "timeout" || effect == "timeout-once") r.effect = Effect::timeout;
  else throw bad("unknown effect '" + std::string(effect) + "'");
  if (r.effect == Effect::timeout && r.point != Point::wait) throw bad("only a wait can time out");
  r.once = effect.ends_with("-once");
  const std::string n(text.substr(at + 1));
  char* end = nullptr;
  r.at = std::strtol(n.c_str(), &end, 10);
  if (n.empty() || *end != '\0' || r.at < 1) throw bad("N must be a positive integer");
  return r;
}

// Armed when the library loads, so that a check never has to ask whether the environment was read.
[[maybe_unused]] const bool armed_from_environment = [] {
  if (const char* spec = std::getenv("AQUAVIS_INJECT_FAULT"); spec && *spec) arm(spec);
  return true;
}();

}  // namespace

namespace detail {
std::atomic<bool> armed{false};

Effect next(Point point) {
  State& s = state();
  std::lock_guard lock(s.mutex);
  const long n = ++s.counts[std::size_t(point)];
  for (const Rule& r : s.rules)
    if (r.point == point && (r.once ? n == r.at : n >= r.at)) {
      ++s.injected;
      return r.effect;
    }
  return Effect::none;
}
}  // namespace detail

void arm(std::string_view spec) {
  std::vector<Rule> rules;
  for (std::size_t start = 0; start < spec.size();) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    if (comma > start) rules.push_back(parse_rule(spec.substr(start, comma - start)));
    start = comma + 1;
  }
  State& s = state();
  std::lock_guard lock(s.mutex);
  s.rules = std::move(rules);
  s.counts = {};
  s.injected = 0;
  detail::armed.store(!s.rules.empty(), std::memory_order_relaxed);
}

void disarm() { arm({}); }

long calls(Point point) {
  State& s = state();
  std::lock_guard lock(s.mutex);
  return s.counts[std::size_t(point)];
}

long injected() {
  State& s = state();
  std::lock_guard lock(s.mutex);
  return s.injected;
}

const char* to_string(Point point) {
  switch (point) {
    case Point::alloc: return "alloc";
    case Point::submit: return "submit";
    case Point::wait: return "wait";
    case Point::build: return "build";
  }
  return "?";
}

}  // namespace aquavis::fault_injection
