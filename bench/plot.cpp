// The plot of a bench run (see write_plot in bench.hpp): one panel per stage and variant, the sizes along
// x, frames/s on a log scale along y, one line per implementation -- aquavis's backends solid with filled
// markers, the OpenCV anchors dashed with hollow ones. Plain OpenCV drawing (imgproc, imgcodecs).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/bench/bench.hpp"
#include "aquavis/error.hpp"

namespace aquavis::bench {
namespace {

constexpr int kWidth = 1800, kColumns = 2, kPanelHeight = 460, kHeader = 96, kFooter = 92;
constexpr int kLeft = 74, kRight = 250, kTop = 40, kBottom = 52;  // a panel's margins around its plot area
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(30, 30, 30), kGrid(225, 225, 225), kMinorGrid(242, 242, 242), kWhite(255, 255, 255);

bool is_anchor(const std::string& impl) { return impl.rfind("opencv", 0) == 0; }

// One line of a panel: an implementation on one device.
struct Series {
  std::string impl, device;
  bool software = false;
  std::string label;
  cv::Scalar colour;
  int marker = 0;  // 0 circle, 1 square, 2 triangle, 3 diamond
  std::map<std::size_t, double> fps;  // size index -> frames/s
};

struct Panel {
  std::string stage, variant;
  std::vector<Series> series;
};

cv::Scalar backend_colour(const std::string& impl, int nth) {
  cv::Scalar base(150, 60, 150);  // other implementations: purple
  if (impl.rfind("cpu", 0) == 0) base = cv::Scalar(190, 110, 20);      // blue (B, G, R)
  if (impl.rfind("vulkan", 0) == 0) base = cv::Scalar(40, 40, 215);    // red
  if (impl.rfind("opencl", 0) == 0) base = cv::Scalar(40, 150, 30);    // green
  const double shade = nth == 0 ? 1.0 : 0.6;  // a second device of the same backend: darker
  return base * shade;
}

cv::Scalar anchor_colour(int nth) {
  static const cv::Scalar palette[] = {{20, 20, 20}, {120, 120, 120}, {0, 115, 200}, {150, 90, 40}};
  return palette[std::size_t(nth) % 4];
}

int backend_marker(const std::string& impl) {
  if (impl.rfind("vulkan", 0) == 0) return 1;
  if (impl.rfind("opencl", 0) == 0) return 2;
  return 0;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour = kInk, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int text_width(const std::string& s, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline).width;
}

void dashed_line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour, int thickness) {
  const double length = std::hypot(b.x - a.x, b.y - a.y), dash = 9, gap = 6;
  if (length <= 0) return;
  const cv::Point2d step = (b - a) * (1.0 / length);
  for (double s = 0; s < length; s += dash + gap) {
    const double e = std::min(s + dash, length);
    cv::line(img, a + step * s, a + step * e, colour, thickness, cv::LINE_AA);
  }
}

void marker(cv::Mat& img, cv::Point c, int kind, const cv::Scalar& colour, bool filled) {
  const int r = 6, t = filled ? cv::FILLED : 2;
  switch (kind) {
    case 1: cv::rectangle(img, c - cv::Point(r - 1, r - 1), c + cv::Point(r - 1, r - 1), colour, t, cv::LINE_AA); break;
    case 2: {
      std::vector<cv::Point> tri{c + cv::Point(0, -r - 1), c + cv::Point(r, r - 1), c + cv::Point(-r, r - 1)};
      if (filled) cv::fillConvexPoly(img, tri, colour, cv::LINE_AA);
      else cv::polylines(img, tri, true, colour, 2, cv::LINE_AA);
      break;
    }
    case 3: {
      std::vector<cv::Point> dia{c + cv::Point(0, -r - 1), c + cv::Point(r + 1, 0), c + cv::Point(0, r + 1), c + cv::Point(-r - 1, 0)};
      if (filled) cv::fillConvexPoly(img, dia, colour, cv::LINE_AA);
      else cv::polylines(img, dia, true, colour, 2, cv::LINE_AA);
      break;
    }
    default: cv::circle(img, c, r, colour, t, cv::LINE_AA);
  }
  if (!filled) cv::circle(img, c, 1, colour, cv::FILLED);
}

std::string fps_label(double v) {
  if (v >= 1000) return fmt::format("{:g}k", v / 1000);
  return fmt::format("{:g}", v);
}

std::string anchor_label(const std::string& impl) {
  static const std::map<std::string, std::string> names{
      {"opencv_gaussianblur_msrcr", "OpenCV MSRCR"}, {"opencv_bgsegm_mog", "OpenCV MOG"},
      {"opencv_mog2", "OpenCV MOG2"},                {"opencv_mog2_ocl", "OpenCV MOG2 OpenCL"},
      {"opencv_mil", "OpenCV MIL"},                  {"opencv_kcf", "OpenCV KCF"},
      {"opencv_csrt", "OpenCV CSRT"},                {"opencv_pipeline", "OpenCV pipeline"}};
  const auto it = names.find(impl);
  return it != names.end() ? it->second : "OpenCV " + impl.substr(std::string("opencv_").size());
}

std::string truncated(const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n - 3) + "..."; }

// Panels in the rows' order; series in first-seen order, labelled by impl (+ #n when a backend has
// several devices), coloured by backend, anchors in greys.
std::vector<Panel> panels_of(const std::vector<BenchRow>& rows, const std::vector<std::pair<int, int>>& sizes) {
  std::vector<Panel> panels;
  for (const auto& r : rows) {
    auto p = std::find_if(panels.begin(), panels.end(), [&](const Panel& x) { return x.stage == r.stage && x.variant == r.variant; });
    if (p == panels.end()) p = panels.insert(panels.end(), Panel{r.stage, r.variant, {}});
    auto s = std::find_if(p->series.begin(), p->series.end(), [&](const Series& x) { return x.impl == r.impl && x.device == r.device; });
    if (s == p->series.end()) {
      Series fresh;
      fresh.impl = r.impl;
      fresh.device = r.device;
      fresh.software = r.software;
      int same_impl = 0, anchors = 0;
      for (const auto& other : p->series) {
        same_impl += other.impl == r.impl;
        anchors += is_anchor(other.impl);
      }
      fresh.label = is_anchor(r.impl) ? anchor_label(r.impl) : r.impl;
      if (same_impl > 0) fresh.label += fmt::format(" #{}", same_impl + 1);
      fresh.colour = is_anchor(r.impl) ? anchor_colour(anchors) : backend_colour(r.impl, same_impl);
      fresh.marker = is_anchor(r.impl) ? anchors % 4 : backend_marker(r.impl);
      s = p->series.insert(p->series.end(), std::move(fresh));
    }
    const auto size = std::find(sizes.begin(), sizes.end(), std::make_pair(r.width, r.height));
    if (r.fps > 0 && size != sizes.end()) s->fps[std::size_t(size - sizes.begin())] = r.fps;
  }
  return panels;
}

void draw_panel(cv::Mat& img, const Panel& panel, const std::vector<std::pair<int, int>>& sizes, cv::Rect area) {
  const int x0 = area.x + kLeft, x1 = area.x + area.width - kRight, y0 = area.y + kTop, y1 = area.y + area.height - kBottom;
  std::string title = panel.stage + (panel.variant.empty() ? "" : " (" + panel.variant + ")");
  text(img, title, {x0, area.y + 26}, 0.75, kInk, 2);
  text(img, "frames/s", {x0 + text_width(title, 0.75, 2) + 14, area.y + 26}, 0.5, cv::Scalar(110, 110, 110));
  double lo = 1e300, hi = 0;
  for (const auto& s : panel.series)
    for (const auto& [i, f] : s.fps) {
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
  if (hi <= 0) {
    text(img, "no results", {x0 + 20, (y0 + y1) / 2}, 0.6);
    return;
  }
  const double dlo = std::floor(std::log10(lo)), dhi = std::max(dlo + 1, std::ceil(std::log10(hi)));
  auto y_of = [&](double f) { return y1 - (std::log10(f) - dlo) / (dhi - dlo) * (y1 - y0); };
  const double slot = double(x1 - x0) / double(std::max<std::size_t>(1, sizes.size()));
  auto x_of = [&](std::size_t i) { return x0 + (double(i) + 0.5) * slot; };
  // Grid: decades labelled, 2x and 5x faint.
  for (double d = dlo; d <= dhi + 1e-9; d += 1) {
    const double v = std::pow(10.0, d);
    for (double m : {2.0, 5.0})
      if (d < dhi) cv::line(img, cv::Point2d(x0, y_of(v * m)), cv::Point2d(x1, y_of(v * m)), kMinorGrid, 1);
    cv::line(img, cv::Point2d(x0, y_of(v)), cv::Point2d(x1, y_of(v)), kGrid, 1);
    const std::string label = fps_label(v);
    text(img, label, {x0 - 10 - text_width(label, 0.5), int(y_of(v)) + 6}, 0.5);
  }
  cv::rectangle(img, {x0, y0}, {x1, y1}, kInk, 1);
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const std::string label = fmt::format("{}x{}", sizes[i].first, sizes[i].second);
    text(img, label, {int(x_of(i)) - text_width(label, 0.5) / 2, y1 + 24}, 0.5);
  }
  // Anchors first, so that aquavis's lines lie on top.
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& s : panel.series) {
      const bool anchor = is_anchor(s.impl);
      if (anchor != (pass == 0)) continue;
      const cv::Point2d* previous = nullptr;
      cv::Point2d last;
      for (const auto& [i, f] : s.fps) {
        const cv::Point2d p(x_of(i), y_of(f));
        if (previous) {
          if (anchor) dashed_line(img, last, p, s.colour, 2);
          else cv::line(img, last, p, s.colour, 3, cv::LINE_AA);
        }
        last = p;
        previous = &last;
      }
      for (const auto& [i, f] : s.fps) marker(img, cv::Point(int(std::lround(x_of(i))), int(std::lround(y_of(f)))), s.marker, s.colour, !anchor);
    }
  // Legend in the right margin.
  int ly = y0 + 14;
  for (const auto& s : panel.series) {
    const int lx = x1 + 18;
    if (is_anchor(s.impl)) dashed_line(img, cv::Point2d(lx, ly - 5), cv::Point2d(lx + 36, ly - 5), s.colour, 2);
    else cv::line(img, {lx, ly - 5}, {lx + 36, ly - 5}, s.colour, 3, cv::LINE_AA);
    marker(img, {lx + 18, ly - 5}, s.marker, s.colour, !is_anchor(s.impl));
    text(img, truncated(s.label, 22), {lx + 46, ly}, 0.5);
    ly += 26;
  }
}

}  // namespace

void write_plot(const std::string& path, const MachineInfo& machine, const std::vector<BenchRow>& rows) {
  std::vector<std::pair<int, int>> sizes;
  for (const auto& r : rows)
    if (std::find(sizes.begin(), sizes.end(), std::make_pair(r.width, r.height)) == sizes.end()) sizes.emplace_back(r.width, r.height);
  std::sort(sizes.begin(), sizes.end(), [](auto a, auto b) { return a.first * a.second < b.first * b.second; });
  const auto panels = panels_of(rows, sizes);
  const int panel_rows = std::max(1, int(panels.size() + kColumns - 1) / kColumns);
  cv::Mat img(kHeader + panel_rows * kPanelHeight + kFooter, kWidth, CV_8UC3, kWhite);
  text(img, "aquavis bench: frames per second by stage and backend (log scale, higher is better)", {24, 38}, 0.95, kInk, 2);
  text(img, fmt::format("{} ({} cores), {}, {}; OpenCV {}; aquavis {}", machine.cpu_model, machine.cores, machine.os,
                        machine.compiler, machine.opencv_version, machine.aquavis_commit),
       {24, 72}, 0.55);
  const int panel_width = kWidth / kColumns;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const cv::Rect area(int(i % kColumns) * panel_width, kHeader + int(i / kColumns) * kPanelHeight, panel_width, kPanelHeight);
    draw_panel(img, panels[i], sizes, area);
  }
  // Footer: which device each backend's line is, and how to read software devices.
  std::map<std::string, std::string> devices;
  for (const auto& r : rows)
    if (!is_anchor(r.impl)) {
      const std::string backend = r.impl.substr(0, r.impl.find('_'));
      std::string& d = devices[backend];
      const std::string entry = r.device + (r.software ? " (software)" : "");
      if (d.find(entry) == std::string::npos) d += (d.empty() ? "" : "; ") + entry;
    }
  int fy = kHeader + panel_rows * kPanelHeight + 24;
  std::string line;
  for (const auto& [backend, d] : devices) line += (line.empty() ? "" : "   ") + backend + ": " + d;
  text(img, truncated(line, 200), {24, fy}, 0.5);
  text(img, "Solid: aquavis; dashed, hollow markers: OpenCV anchors in the same run. Software devices (lavapipe, PoCL, "
            "the CPU) show API overhead and CPU speed, not GPU speed.",
       {24, fy + 30}, 0.5);
  std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, 6};
  bool ok = false;
  try {
    ok = cv::imwrite(path, img, params);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(ErrorKind::io, path + ": cannot write the plot (a .png path in a writable folder)");
}

}  // namespace aquavis::bench
