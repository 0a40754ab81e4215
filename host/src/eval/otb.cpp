#include "aquavis/otb.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "aquavis/error.hpp"

namespace aquavis::otb {
namespace fs = std::filesystem;

namespace {

// The fields of a row: runs of commas and white space separate them (OTB's files use all three).
std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  const auto separator = [&](std::size_t k) { return line[k] == ',' || std::isspace(static_cast<unsigned char>(line[k])); };
  while (i < line.size()) {
    while (i < line.size() && separator(i)) ++i;
    const std::size_t start = i;
    while (i < line.size() && !separator(i)) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

}  // namespace

std::vector<std::optional<Box>> parse_groundtruth(std::string_view text, const std::string& name) {
  std::vector<std::optional<Box>> rows;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line.erase(std::remove(line.begin(), line.end(), '\r'), line.end());
    std::vector<double> v;
    for (const std::string& token : fields_of(line)) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(token, &used));
        if (used != token.size()) throw std::invalid_argument(token);
      } catch (const std::exception&) {
        throw Error(ErrorKind::io, name + ":" + std::to_string(number) + ": '" + token + "' is not a number");
      }
    }
    if (v.empty()) continue;  // a blank line (e.g. at the end)
    if (v.size() != 4 && v.size() != 8)
      throw Error(ErrorKind::io, name + ":" + std::to_string(number) + ": expected 4 (x,y,w,h) or 8 (polygon) values, got " +
                                     std::to_string(v.size()));
    if (std::any_of(v.begin(), v.end(), [](double d) { return !std::isfinite(d); })) {
      rows.emplace_back();
      continue;
    }
    Box b;
    if (v.size() == 4) {
      b = {v[0] - 1, v[1] - 1, v[2], v[3]};  // 1-based (MATLAB) -> 0-based
    } else {
      double x0 = v[0], x1 = v[0], y0 = v[1], y1 = v[1];
      for (int i = 2; i < 8; i += 2) x0 = std::min(x0, v[i]), x1 = std::max(x1, v[i]), y0 = std::min(y0, v[i + 1]), y1 = std::max(y1, v[i + 1]);
      b = {x0 - 1, y0 - 1, x1 - x0, y1 - y0};  // VOT corners are 1-based too
    }
    if (b.w <= 0 || b.h <= 0) rows.emplace_back();
    else rows.push_back(b);
  }
  if (rows.empty()) throw Error(ErrorKind::io, name + ": no ground-truth rows");
  return rows;
}

std::vector<std::optional<Box>> read_groundtruth(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ErrorKind::io, file.string() + ": cannot read the ground truth");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_groundtruth(text.str(), file.string());
}

Sequence open_sequence(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw Error(ErrorKind::io, root.string() + ": not a sequence folder");
  Sequence s;
  s.root = root;
  s.name = root.filename().empty() ? root.parent_path().filename().string() : root.filename().string();
  for (const char* name : {"groundtruth_rect.txt", "groundtruth.txt"})
    if (fs::exists(root / name, ec)) {
      s.truth = read_groundtruth(root / name);
      return s;
    }
  throw Error(ErrorKind::io, root.string() + ": no groundtruth_rect.txt (OTB) or groundtruth.txt (VOT)");
}

Scores score(const std::vector<std::optional<Box>>& boxes, const std::vector<std::optional<Box>>& truth) {
  Scores s;
  s.success.assign(21, 0.0);
  s.precision.assign(51, 0.0);
  double error_sum = 0;
  int with_box = 0;
  for (std::size_t i = 1; i < std::min(boxes.size(), truth.size()); ++i) {  // frame 1 is the initial box
    if (!truth[i]) continue;
    ++s.frames;
    if (!boxes[i]) continue;  // lost: a miss at every threshold
    const double overlap = iou(*boxes[i], *truth[i]);
    const double error = std::hypot(boxes[i]->cx() - truth[i]->cx(), boxes[i]->cy() - truth[i]->cy());
    for (int t = 0; t <= 20; ++t)
      if (overlap > t * 0.05) s.success[std::size_t(t)] += 1;
    for (int t = 0; t <= 50; ++t)
      if (error <= t) s.precision[std::size_t(t)] += 1;
    error_sum += error;
    ++with_box;
  }
  if (s.frames == 0) return s;
  for (auto& v : s.success) v /= s.frames;
  for (auto& v : s.precision) v /= s.frames;
  s.success_rate = s.success[10];
  s.precision20 = s.precision[20];
  double sum = 0;
  for (double v : s.success) sum += v;
  s.auc = sum / double(s.success.size());
  s.mean_centre_error = with_box ? error_sum / with_box : 0.0;
  return s;
}

namespace {

void draw_panel(cv::Mat& canvas, cv::Rect area, const std::string& title, const std::string& xlabel, double xmax,
                const std::vector<Curve>& curves, bool success) {
  static const cv::Scalar colours[] = {{200, 60, 30}, {40, 40, 220}, {30, 160, 30}, {200, 0, 200}, {0, 150, 220}, {90, 90, 90}, {140, 80, 0}};
  const int left = area.x + 60, right = area.x + area.width - 20, top = area.y + 40, bottom = area.y + area.height - 50;
  const auto px = [&](double x) { return int(left + (right - left) * x / xmax); };
  const auto py = [&](double y) { return int(bottom - (bottom - top) * y); };
  cv::rectangle(canvas, {left, top}, {right, bottom}, {0, 0, 0}, 1);
  for (int i = 0; i <= 10; ++i) {
    const double y = i / 10.0, x = xmax * i / 10.0;
    cv::line(canvas, {left, py(y)}, {right, py(y)}, {225, 225, 225}, 1);
    cv::putText(canvas, cv::format("%.1f", y), {area.x + 22, py(y) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(canvas, success ? cv::format("%.1f", x) : cv::format("%d", int(x)), {px(x) - 10, bottom + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::putText(canvas, title, {left, area.y + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(canvas, xlabel, {(left + right) / 2 - 60, bottom + 38}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  // Legend sorted as the toolkit does: best first.
  std::vector<std::size_t> order(curves.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::size_t i) { return success ? curves[i].scores.auc : curves[i].scores.precision20; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) > key(b); });
  // Both legends sit low: success curves fall to the right, precision curves rise to the right.
  int legend_y = bottom - 18 * int(curves.size());
  for (std::size_t rank = 0; rank < order.size(); ++rank) {
    const std::size_t i = order[rank];
    const cv::Scalar colour = colours[i % std::size(colours)];
    const std::vector<double>& ys = success ? curves[i].scores.success : curves[i].scores.precision;
    std::vector<cv::Point> pts;
    for (std::size_t k = 0; k < ys.size(); ++k) pts.emplace_back(px(xmax * double(k) / double(ys.size() - 1)), py(ys[k]));
    cv::polylines(canvas, pts, false, colour, 2, cv::LINE_AA);
    const std::string label = cv::format("%s [%.3f]", curves[i].label.c_str(), key(i));
    const int lx = success ? left + 10 : right - 300;
    cv::line(canvas, {lx, legend_y - 4}, {lx + 24, legend_y - 4}, colour, 2, cv::LINE_AA);
    cv::putText(canvas, label, {lx + 30, legend_y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    legend_y += 18;
  }
}

}  // namespace

void write_plots(const fs::path& png, const std::string& title, const std::vector<Curve>& curves) {
  cv::Mat canvas(480, 1100, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_panel(canvas, {0, 0, 550, 480}, "Success plot: " + title + " (AUC)", "overlap threshold", 1.0, curves, true);
  draw_panel(canvas, {550, 0, 550, 480}, "Precision plot: " + title + " (at 20 px)", "location error threshold (px)", 50.0, curves,
             false);
  std::error_code ec;
  if (png.has_parent_path()) fs::create_directories(png.parent_path(), ec);
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", canvas, bytes)) throw Error(ErrorKind::io, png.string() + ": cannot encode the plot");
  // Through a hidden temporary and a rename: a full disk leaves no half plot and no temporary.
  std::string hidden = png.filename().string();  // ".NAME.partial", built in place (GCC 12's -Wrestrict misreads "." + name)
  hidden.insert(hidden.begin(), '.');
  hidden.append(".partial");
  const fs::path partial = png.parent_path() / hidden;
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      fs::remove(partial, ec);
      throw Error(ErrorKind::io, png.string() + ": cannot write the plot (disk full, or the folder is not writable?)");
    }
  }
  fs::rename(partial, png, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw Error(ErrorKind::io, png.string() + ": cannot write the plot: " + ec.message());
  }
}

}  // namespace aquavis::otb
