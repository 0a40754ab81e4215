// The nano tracker on the tracking sequences of $AQUAVIS_DATA/tracking (every folder there; skipped when
// unset): its mean success AUC must beat OpenCV CSRT's on the same sequences by a margin. Measured on
// the 11 shared sequences (2-vCPU VM): nano 0.709, CSRT 0.528 (eval track --anchors gives the same).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <opencv2/tracking.hpp>

#include "aquavis/io.hpp"
#include "aquavis/otb.hpp"
#include "aquavis/tracker.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

struct Sequence {
  otb::Sequence seq;
  std::vector<HostImage> frames;
};

std::vector<Sequence> load(const fs::path& root) {
  std::vector<fs::path> dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  std::vector<Sequence> out;
  for (const fs::path& d : dirs) {
    Sequence s{otb::open_sequence(d), {}};
    auto source = io::open_source(s.seq.root);
    for (std::size_t i = 0; i < s.seq.truth.size(); ++i) {
      auto frame = source->next();
      if (!frame) break;
      s.frames.push_back(std::move(frame->image));
    }
    out.push_back(std::move(s));
  }
  return out;
}

cv::Mat as_mat(const HostImage& f) {
  return cv::Mat(f.desc.height, f.desc.width, CV_8UC(f.desc.channels), const_cast<std::uint8_t*>(f.bytes.data()));
}

double nano_auc(const Sequence& s) {
  auto device = open_device(Backend::cpu, 0);
  auto tracker = make_nano_tracker(*device, NanoParams{});
  std::vector<std::optional<Box>> boxes;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    if (i == 0) {
      boxes.push_back(tracker->init(s.frames[0].view(), *s.seq.truth[0]).box);
      continue;
    }
    const TrackResult r = tracker->update(s.frames[i].view());
    boxes.push_back(r.state == TrackState::lost ? std::nullopt : std::optional<Box>(r.box));
  }
  return otb::score(boxes, s.seq.truth).auc;
}

double csrt_auc(const Sequence& s) {  // as eval track's anchor
  cv::Ptr<cv::Tracker> t = cv::TrackerCSRT::create();
  const Box& b = *s.seq.truth[0];
  t->init(as_mat(s.frames[0]), cv::Rect(int(std::lround(b.x)), int(std::lround(b.y)), int(std::lround(b.w)), int(std::lround(b.h))));
  std::vector<std::optional<Box>> boxes{b};
  for (std::size_t i = 1; i < s.frames.size(); ++i) {
    cv::Rect r;
    bool ok = false;
    try {
      ok = t->update(as_mat(s.frames[i]), r);
    } catch (const cv::Exception&) {
    }
    boxes.push_back(ok ? std::optional<Box>(Box{double(r.x), double(r.y), double(r.width), double(r.height)}) : std::nullopt);
  }
  return otb::score(boxes, s.seq.truth).auc;
}

TEST(NanoTrackingData, NanoBeatsOpenCvCsrtOnTheSharedSequences) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  const std::vector<Sequence> seqs = load(fs::path(root) / "tracking");
  ASSERT_FALSE(seqs.empty());
  double nano = 0, csrt = 0;
  for (const Sequence& s : seqs) {
    const double n = nano_auc(s), c = csrt_auc(s);
    std::cout << s.seq.name << ": nano AUC " << n << ", CSRT AUC " << c << "\n";
    nano += n / double(seqs.size());
    csrt += c / double(seqs.size());
  }
  std::cout << "mean AUC over " << seqs.size() << " sequences: nano " << nano << ", CSRT " << csrt << "\n";
  RecordProperty("nano_mean_auc", std::to_string(nano));
  RecordProperty("csrt_mean_auc", std::to_string(csrt));
  // The acceptance margin; measured +0.18 on the 11 shared sequences.
  EXPECT_GT(nano, csrt + 0.05);
}

}  // namespace
