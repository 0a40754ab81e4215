// aquavis eval detect CDNET_DIR: CDnet 2014 scores of the detector (and, with --anchors, of OpenCV's
// bgsegm MOG and MOG2 on the same frames, without post-processing, mask threshold 200).
#include <spdlog/spdlog.h>

#include <iostream>
#include <opencv2/bgsegm.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aquavis/cdnet.hpp"
#include "aquavis/detector.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"
#include "detect_options.hpp"

namespace aquavis::cli {
namespace {

HostImage read_image(const std::filesystem::path& p, int flags) {
  const cv::Mat m = cv::imread(p.string(), flags);
  if (m.empty()) throw Error(ErrorKind::io, p.string() + ": cannot decode the image");
  HostImage img(ImageDesc{m.cols, m.rows, m.channels(), PixelFormat::u8});
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), img.desc.row_bytes(), img.bytes.data() + img.desc.row_bytes() * std::size_t(y));
  return img;
}

void print(const std::string& name, const cdnet::Counts& c) {
  std::printf("%-28s recall %.3f  precision %.3f  F %.3f  PWC %.3f\n", name.c_str(), c.recall(), c.precision(), c.f_measure(), c.pwc());
}

struct EvalDetectCommand {
  std::string root;
  bool grey = false, anchors = false;
  DetectOptions detect;
  DeviceOptions device;

  void run() const {
    const auto seq = cdnet::open_sequence(root);
    const int flags = grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
    auto dev = device.open();
    const DetectorParams params = detect.resolved();
    Detector detector(*dev, params);
    detect.apply_roi(detector);
    cv::Ptr<cv::BackgroundSubtractor> mog, mog2;
    if (anchors) {
      mog = cv::bgsegm::createBackgroundSubtractorMOG();
      mog2 = cv::createBackgroundSubtractorMOG2(500, 16, false);
    }
    cdnet::Counts ours, mog_counts, mog2_counts;
    Progress progress(seq.last_scored, true);
    for (int n = 1; n <= seq.last_scored; ++n) {
      const HostImage img = read_image(seq.inputs[std::size_t(n - 1)], flags);
      const Detection d = detector.detect(img.view());
      cv::Mat m_mog, m_mog2;
      if (anchors) {
        const cv::Mat frame(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
        mog->apply(frame, m_mog);
        mog2->apply(frame, m_mog2);
      }
      if (n >= seq.first_scored) {
        const HostImage gt = read_image(seq.groundtruth[std::size_t(n - 1)], cv::IMREAD_GRAYSCALE);
        ours.add(d.scale == 1 ? d.mask.view() : full_frame_mask(d, img.desc).view(), gt.view(), seq.roi.view());
        for (auto [m, counts] : {std::pair{&m_mog, &mog_counts}, std::pair{&m_mog2, &mog2_counts}}) {
          if (!anchors) break;
          cv::Mat binary = *m > 200;
          counts->add(ConstImageView{binary.ptr<std::uint8_t>(0), gt.desc, std::size_t(binary.step)}, gt.view(), seq.roi.view());
        }
      }
      progress.tick();
    }
    progress.done();
    std::printf("%s: frames %d-%d scored (%s)\n", root.c_str(), seq.first_scored, seq.last_scored, grey ? "grey" : "colour");
    print(std::string("aquavis ") + (params.background.method == BackgroundMethod::gbm ? "gbm" : "gmm") + " + morphology '" +
              params.regions.morphology + "'",
          ours);
    if (anchors) {
      print("opencv bgsegm MOG (K=4)", mog_counts);
      print("opencv MOG2", mog2_counts);
    }
  }
};

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "score a stage against ground truth");
  eval->require_subcommand(1);
  auto state = std::make_shared<EvalDetectCommand>();
  auto* cmd = eval->add_subcommand("detect", "CDnet 2014 recall, precision, F-measure and PWC of a sequence");
  cmd->add_option("CDNET_DIR", state->root, "a CDnet sequence: input/, groundtruth/, ROI.bmp, temporalROI.txt")->required();
  cmd->add_flag("--grey", state->grey, "detect on grey frames (default: colour)");
  cmd->add_flag("--anchors", state->anchors, "also run OpenCV bgsegm MOG and MOG2 on the same frames");
  state->detect.add_to(*cmd, DetectOptions::standalone_defaults());
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
  add_eval_track_command(*eval);
}

}  // namespace aquavis::cli
