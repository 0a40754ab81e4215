#include "detection_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"
#include "cli_common.hpp"

namespace aquavis::cli {
namespace {

struct Group {
  std::string label;
  std::function<bool(const SequenceScores&)> keep;
};

// The summary rows: each category, then each split that has sequences, then all.
std::vector<Group> groups(const DetectionReport& r) {
  std::vector<Group> g;
  for (const auto& c : r.categories())
    g.push_back({"category " + c, [c](const SequenceScores& s) { return s.category == c; }});
  for (const auto split : {cdnet::Split::tuning, cdnet::Split::validation}) {
    const auto in = [split](const SequenceScores& s) { return s.split == split; };
    if (std::any_of(r.sequences.begin(), r.sequences.end(), in)) g.push_back({std::string(to_string(split)) + " split", in});
  }
  const auto outside = [](const SequenceScores& s) { return !s.split; };
  if (std::any_of(r.sequences.begin(), r.sequences.end(), outside) && !std::all_of(r.sequences.begin(), r.sequences.end(), outside))
    g.push_back({"outside the split", outside});
  g.push_back({"all", [](const SequenceScores&) { return true; }});
  return g;
}

std::string split_name(const SequenceScores& s) { return s.split ? to_string(*s.split) : "-"; }

nlohmann::json scores_json(const cdnet::Counts& c) {
  return {{"recall", c.recall()}, {"precision", c.precision()}, {"f", c.f_measure()}, {"pwc", c.pwc()},
          {"tp", c.tp},           {"fp", c.fp},                 {"fn", c.fn},          {"tn", c.tn}};
}

nlohmann::json mean_json(const cdnet::MeanScores& m) {
  return {{"sequences", m.sequences}, {"recall", m.recall}, {"precision", m.precision}, {"f", m.f_measure}, {"pwc", m.pwc}};
}

}  // namespace

std::vector<std::string> DetectionReport::categories() const {
  std::vector<std::string> out;
  for (const auto& s : sequences)
    if (std::find(out.begin(), out.end(), s.category) == out.end()) out.push_back(s.category);
  return out;
}

void print_report(const DetectionReport& r) {
  std::printf("%s\n", r.setup.c_str());
  for (const auto& s : r.sequences) {
    std::printf("%s (%s, %s): %d frames, %d scored\n", s.name.c_str(), s.category.c_str(), split_name(s).c_str(), s.frames, s.scored);
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const auto& c = s.methods[m].counts;
      std::printf("  %-14s recall %.3f  precision %.3f  F %.3f  PWC %6.3f  %6.2f ms/frame\n", r.methods[m].c_str(), c.recall(),
                  c.precision(), c.f_measure(), c.pwc(), s.methods[m].ms_per_frame);
    }
  }
  for (const auto& g : groups(r)) {
    const auto n = r.mean(0, g.keep).sequences;
    std::printf("mean over %s (%d sequences):\n", g.label.c_str(), n);
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const auto s = r.mean(m, g.keep);
      std::printf("  %-14s recall %.3f  precision %.3f  F %.3f  PWC %6.3f\n", r.methods[m].c_str(), s.recall, s.precision, s.f_measure,
                  s.pwc);
    }
  }
}

std::string markdown(const DetectionReport& r) {
  std::string md = "<!-- " + r.setup + " -->\n\n| sequence | category | split |";
  for (const auto& m : r.methods) md += " " + m + " F |";
  md += "\n|---|---|---|";
  for (std::size_t m = 0; m < r.methods.size(); ++m) md += "---|";
  md += "\n";
  auto best_of = [&](auto score) {
    std::size_t best = 0;
    for (std::size_t m = 1; m < r.methods.size(); ++m)
      if (score(m) > score(best)) best = m;
    return best;
  };
  for (const auto& s : r.sequences) {
    md += fmt::format("| {} | {} | {} |", s.name, s.category, split_name(s));
    const auto best = best_of([&](std::size_t m) { return s.methods[m].counts.f_measure(); });
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const double f = s.methods[m].counts.f_measure();
      md += m == best ? fmt::format(" **{:.3f}** |", f) : fmt::format(" {:.3f} |", f);
    }
    md += "\n";
  }
  md += "\n| mean over | sequences | method | recall | precision | F | PWC |\n|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups(r))
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const auto s = r.mean(m, g.keep);
      md += fmt::format("| {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} |\n", g.label, s.sequences, r.methods[m], s.recall,
                        s.precision, s.f_measure, s.pwc);
    }
  return md;
}

nlohmann::json to_json(const DetectionReport& r) {
  nlohmann::json j{{"setup", r.setup}, {"methods", r.methods}, {"sequences", nlohmann::json::array()}, {"means", nlohmann::json::array()}};
  for (const auto& s : r.sequences) {
    nlohmann::json seq{{"name", s.name},     {"category", s.category},
                       {"split", s.split ? nlohmann::json(to_string(*s.split)) : nlohmann::json(nullptr)},
                       {"frames", s.frames}, {"scored", s.scored},
                       {"mask_digest", fmt::format("{:016x}", s.mask_digest)},
                       {"methods", nlohmann::json::object()}};
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      auto score = scores_json(s.methods[m].counts);
      score["ms_per_frame"] = s.methods[m].ms_per_frame;
      seq["methods"][r.methods[m]] = score;
    }
    j["sequences"].push_back(seq);
  }
  for (const auto& g : groups(r)) {
    nlohmann::json mean{{"over", g.label}, {"methods", nlohmann::json::object()}};
    for (std::size_t m = 0; m < r.methods.size(); ++m) mean["methods"][r.methods[m]] = mean_json(r.mean(m, g.keep));
    j["means"].push_back(mean);
  }
  return j;
}

void write_f_plot(const std::filesystem::path& png, const DetectionReport& r) {
  // Bars grouped by sequence, then the mean of each split and of all: the F axis from 0 to 1.
  struct Bars {
    std::string label;
    std::vector<double> f;
  };
  std::vector<Bars> bars;
  for (const auto& s : r.sequences) {
    Bars b{s.name, {}};
    for (const auto& m : s.methods) b.f.push_back(m.counts.f_measure());
    bars.push_back(b);
  }
  for (const auto& g : groups(r)) {
    if (g.label.rfind("category ", 0) == 0) continue;
    Bars b{"mean " + g.label, {}};
    for (std::size_t m = 0; m < r.methods.size(); ++m) b.f.push_back(r.mean(m, g.keep).f_measure);
    bars.push_back(b);
  }
  const int nm = int(r.methods.size()), bar = 7, gap = 10, left = 50, top = 40, plot_h = 300, label_h = 170;
  const int group_w = nm * bar + gap, width = std::max(left + int(bars.size()) * group_w + 20, 200 + 110 * nm);
  cv::Mat canvas(top + plot_h + label_h + 30, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  static const cv::Scalar palette[] = {{40, 40, 200}, {180, 120, 30}, {60, 160, 60}, {30, 150, 220}, {160, 60, 160}, {120, 120, 120},
                                       {200, 200, 60}, {90, 60, 20}};
  const auto y_of = [&](double f) { return top + plot_h - int(std::clamp(f, 0.0, 1.0) * plot_h + 0.5); };
  for (int t = 0; t <= 10; t += 2) {
    const int y = y_of(t / 10.0);
    cv::line(canvas, {left, y}, {width - 10, y}, grid);
    cv::putText(canvas, fmt::format("{:.1f}", t / 10.0), {8, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  cv::putText(canvas, "F-measure per sequence (CDnet 2014 rules)", {left, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black);
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const int x0 = left + int(i) * group_w + gap / 2;
    for (int m = 0; m < nm; ++m)
      cv::rectangle(canvas, cv::Point(x0 + m * bar, y_of(bars[i].f[std::size_t(m)])), cv::Point(x0 + (m + 1) * bar - 2, y_of(0)),
                    palette[m % 8], cv::FILLED);
    // The label, written sideways under its group.
    cv::Mat text(16, label_h, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(text, bars[i].label, {label_h - 8 - cv::getTextSize(bars[i].label, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, nullptr).width, 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
    cv::rotate(text, text, cv::ROTATE_90_CLOCKWISE);
    const int lx = std::min(x0 + nm * bar / 2 - 8, canvas.cols - text.cols);
    text.copyTo(canvas(cv::Rect(lx, y_of(0) + 4, text.cols, text.rows)));
  }
  for (int m = 0; m < nm; ++m) {
    const cv::Point at(left + m * 110, canvas.rows - 12);
    cv::rectangle(canvas, at + cv::Point(0, -9), at + cv::Point(9, 0), palette[m % 8], cv::FILLED);
    cv::putText(canvas, r.methods[std::size_t(m)], at + cv::Point(13, 0), cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  std::error_code ec;
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path(), ec);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", canvas, bytes)) throw Error(ErrorKind::io, png.string() + ": cannot encode the plot");
  write_text_file(png.string(), std::string(bytes.begin(), bytes.end()), "--plot");
}

}  // namespace aquavis::cli
