#include "aquavis/cdnet.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "../io/image_decode.hpp"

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

// The number a frame's name ends in: in000123.jpg -> 123; -1 when the stem does not end in digits.
int frame_number(const fs::path& p) {
  const std::string stem = p.stem().string();
  std::size_t i = stem.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(stem[i - 1]))) --i;
  if (i == stem.size() || stem.size() - i > 9) return -1;
  return std::stoi(stem.substr(i));
}

// ROI.bmp, or without one an all-255 mask the size of the first frame (decoded for its size only then).
HostImage read_roi(const fs::path& root, const fs::path& first_frame) {
  const fs::path file = root / "ROI.bmp";
  if (!fs::exists(file)) {
    const cv::Mat first = io::decode_image_file(first_frame, cv::IMREAD_UNCHANGED);
    if (first.empty()) throw Error(ErrorKind::io, first_frame.string() + ": cannot decode the image");
    HostImage all(ImageDesc{first.cols, first.rows, 1, PixelFormat::u8});
    std::fill(all.bytes.begin(), all.bytes.end(), std::uint8_t(255));
    return all;
  }
  const cv::Mat roi = io::decode_image_file(file, cv::IMREAD_GRAYSCALE);
  if (roi.empty()) throw Error(ErrorKind::io, file.string() + ": unreadable");
  HostImage img(ImageDesc{roi.cols, roi.rows, 1, PixelFormat::u8});
  for (int y = 0; y < roi.rows; ++y) std::copy_n(roi.ptr<std::uint8_t>(y), roi.cols, img.bytes.data() + std::size_t(y) * roi.cols);
  return img;
}

}  // namespace

int Sequence::scored_frames() const {
  return int(std::count_if(frames.begin(), frames.end(), [](const Frame& f) { return f.scored; }));
}

Sequence open_sequence(const fs::path& root) {
  Sequence s;
  s.root = root;
  s.name = fs::path(root).lexically_normal().filename().string();
  if (s.name.empty()) s.name = fs::path(root).lexically_normal().parent_path().filename().string();
  const auto inputs = images_in(root / "input");
  if (inputs.empty()) throw Error(ErrorKind::io, (root / "input").string() + ": no input frames");
  std::map<int, fs::path> truth;
  if (fs::is_directory(root / "groundtruth"))
    for (const auto& p : images_in(root / "groundtruth"))
      if (const int n = frame_number(p); n >= 0) truth[n] = p;
  if (truth.empty()) throw Error(ErrorKind::io, (root / "groundtruth").string() + ": no ground-truth masks");
  const fs::path temporal = root / "temporalROI.txt";
  if (fs::exists(temporal)) {
    std::ifstream t(temporal);
    if (!(t >> s.first_scored >> s.last_scored) || s.first_scored < 0 || s.last_scored < s.first_scored)
      throw Error(ErrorKind::io, temporal.string() + ": expected two frame numbers 'first last'");
  } else {
    s.first_scored = truth.begin()->first;
    s.last_scored = truth.rbegin()->first;
  }
  for (const auto& p : inputs) {
    Frame f;
    f.input = p;
    f.number = frame_number(p);
    if (f.number < 0) throw Error(ErrorKind::io, p.string() + ": a frame's name must end in its number (in000123.jpg)");
    if (f.number > s.last_scored) continue;
    f.scored = f.number >= s.first_scored;
    if (f.scored) {
      const auto gt = truth.find(f.number);
      if (gt == truth.end())
        throw Error(ErrorKind::io, root.string() + ": frame " + std::to_string(f.number) + " is scored (temporalROI " +
                                       std::to_string(s.first_scored) + "-" + std::to_string(s.last_scored) +
                                       ") but has no ground truth in groundtruth/");
      f.groundtruth = gt->second;
    }
    s.frames.push_back(std::move(f));
  }
  if (s.scored_frames() == 0)
    throw Error(ErrorKind::io, root.string() + ": no input frame is numbered inside the scored range " + std::to_string(s.first_scored) +
                                   "-" + std::to_string(s.last_scored));
  s.roi = read_roi(root, s.frames.front().input);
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

Counts& Counts::operator+=(const Counts& o) {
  tp += o.tp;
  fp += o.fp;
  fn += o.fn;
  tn += o.tn;
  return *this;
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

MeanScores mean_scores(const std::vector<Counts>& per_sequence) {
  MeanScores m;
  m.sequences = int(per_sequence.size());
  if (per_sequence.empty()) return m;
  for (const Counts& c : per_sequence) {
    m.recall += c.recall();
    m.precision += c.precision();
    m.f_measure += c.f_measure();
    m.pwc += c.pwc();
  }
  const double n = double(per_sequence.size());
  m.recall /= n;
  m.precision /= n;
  m.f_measure /= n;
  m.pwc /= n;
  return m;
}

}  // namespace aquavis::cdnet
