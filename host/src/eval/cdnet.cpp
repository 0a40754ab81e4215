#include "aquavis/cdnet.hpp"

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"

namespace aquavis::cdnet {
namespace fs = std::filesystem;
namespace {

std::vector<fs::path> images_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && io::is_image_file(e.path())) out.push_back(e.path());
  if (ec) throw Error(ErrorKind::io, dir.string() + ": cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

Sequence open_sequence(const fs::path& root) {
  Sequence s;
  s.root = root;
  s.inputs = images_in(root / "input");
  if (s.inputs.empty()) throw Error(ErrorKind::io, (root / "input").string() + ": no input frames");
  s.groundtruth = images_in(root / "groundtruth");
  const cv::Mat roi = cv::imread((root / "ROI.bmp").string(), cv::IMREAD_GRAYSCALE);
  if (roi.empty()) throw Error(ErrorKind::io, (root / "ROI.bmp").string() + ": missing or unreadable");
  s.roi = HostImage(ImageDesc{roi.cols, roi.rows, 1, PixelFormat::u8});
  for (int y = 0; y < roi.rows; ++y) std::copy_n(roi.ptr<std::uint8_t>(y), roi.cols, s.roi.bytes.data() + std::size_t(y) * roi.cols);
  std::ifstream t(root / "temporalROI.txt");
  if (!(t >> s.first_scored >> s.last_scored) || s.first_scored < 1 || s.last_scored < s.first_scored)
    throw Error(ErrorKind::io, (root / "temporalROI.txt").string() + ": expected two frame numbers 'first last'");
  if (std::size_t(s.last_scored) > s.groundtruth.size())
    throw Error(ErrorKind::io, root.string() + ": temporalROI.txt scores frame " + std::to_string(s.last_scored) + " but there are " +
                                   std::to_string(s.groundtruth.size()) + " ground-truth frames");
  return s;
}

void Counts::add(ConstImageView mask, ConstImageView gt, ConstImageView roi) {
  if (!(mask.desc == gt.desc) || !(mask.desc == roi.desc) || mask.desc.channels != 1)
    throw Error(ErrorKind::invalid_argument, "CDnet scoring needs one-channel mask, ground truth and ROI of one size, got " +
                                                 to_string(mask.desc) + ", " + to_string(gt.desc) + ", " + to_string(roi.desc));
  for (int y = 0; y < mask.desc.height; ++y)
    for (int x = 0; x < mask.desc.width; ++x) {
      const std::uint8_t g = gt.row(y)[x];
      if (roi.row(y)[x] != 255 || g == 85 || g == 170) continue;
      const bool truth = g == 255, said = mask.row(y)[x] == 255;
      tp += truth && said;
      fn += truth && !said;
      fp += !truth && said;
      tn += !truth && !said;
    }
}

double Counts::recall() const { return tp + fn ? double(tp) / double(tp + fn) : 0.0; }
double Counts::precision() const { return tp + fp ? double(tp) / double(tp + fp) : 0.0; }
double Counts::f_measure() const {
  const double r = recall(), p = precision();
  return r + p > 0 ? 2 * r * p / (r + p) : 0.0;
}
double Counts::pwc() const {
  const std::uint64_t all = tp + fp + fn + tn;
  return all ? 100.0 * double(fp + fn) / double(all) : 0.0;
}

}  // namespace aquavis::cdnet
