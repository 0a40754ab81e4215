// aquavis eval detect DIR...: CDnet 2014 scores of the detector over many sequences (and, with
// --anchors, of OpenCV's background subtractors on the same frames, in the same pass): per sequence, per
// category and per split (aquavis/detection_split.hpp), as text, markdown, JSON and a bar plot.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <opencv2/bgsegm.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/background_segm.hpp>

#include "aquavis/cdnet.hpp"
#include "aquavis/detection_split.hpp"
#include "aquavis/detector.hpp"
#include "aquavis/error.hpp"
#include "cli_common.hpp"
#include "detect_options.hpp"
#include "detection_report.hpp"
#include "stop_signals.hpp"
#include "json_text.hpp"
#include "../io/image_decode.hpp"

namespace aquavis::cli {
namespace {

using Clock = std::chrono::steady_clock;

HostImage to_host(const cv::Mat& m) {
  HostImage img(ImageDesc{m.cols, m.rows, m.channels(), PixelFormat::u8});
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), img.desc.row_bytes(), img.bytes.data() + img.desc.row_bytes() * std::size_t(y));
  return img;
}

cv::Mat read(const std::filesystem::path& p, int flags) {
  cv::Mat m = io::decode_image_file(p, flags);  // OpenCV's own exceptions (a header over its limits) as Error(io)
  if (m.empty()) throw Error(ErrorKind::io, p.string() + ": cannot decode the image");
  return m;
}

// OpenCV's subtractors with their own defaults (MOG2 and KNN with their shadow detection: shadow pixels
// are 127 and count as background, as CDnet's scorer reads a mask > 200 as motion here).
struct Anchor {
  std::string name;
  cv::Ptr<cv::BackgroundSubtractor> (*make)();
};
const Anchor kAnchors[] = {
    {"MOG", [] { return cv::Ptr<cv::BackgroundSubtractor>(cv::bgsegm::createBackgroundSubtractorMOG()); }},
    {"MOG2", [] { return cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorMOG2()); }},
    {"KNN", [] { return cv::Ptr<cv::BackgroundSubtractor>(cv::createBackgroundSubtractorKNN()); }},
    {"CNT", [] { return cv::Ptr<cv::BackgroundSubtractor>(cv::bgsegm::createBackgroundSubtractorCNT()); }},
    {"GSOC", [] { return cv::Ptr<cv::BackgroundSubtractor>(cv::bgsegm::createBackgroundSubtractorGSOC()); }},
};

void add_digest(std::uint64_t& h, ConstImageView mask) {
  for (int y = 0; y < mask.desc.height; ++y)
    for (int x = 0; x < mask.desc.width; ++x) h = (h ^ mask.row(y)[x]) * 0x100000001b3ull;
}

std::string describe(const DetectorParams& p) {
  const auto& b = p.background;
  std::string s = b.method == BackgroundMethod::gbm ? "gbm" : fmt::format("gmm K={}", b.components);
  s += fmt::format(" T={} d={} history={} min_sigma={} morphology '{}' min_area={}", b.background_ratio, b.match_sigmas, b.history,
                   b.min_sigma, p.regions.morphology, p.regions.min_area);
  if (p.downscale > 1) s += fmt::format(" downscale={}", p.downscale);
  return s;
}

struct EvalDetectCommand {
  std::vector<std::string> roots;
  std::vector<std::string> sets;
  std::string split = "all", json, markdown_file, plot;
  bool grey = false, anchors = false, quiet = false;
  DetectOptions detect;
  DeviceOptions device;

  DetectorParams params() const {
    PipelineParams p = DetectOptions::standalone_defaults();
    detect.apply(p);
    apply_set_options(sets, p);
    validate(p.detect);
    return p.detect;
  }

  // Throws Interrupted when a stop signal came.
  SequenceScores score(const cdnet::Sequence& seq, Device& dev, const DetectorParams& params, const StopSignals& stop) const {
    SequenceScores out{seq.name, cdnet::category_of(seq.name), cdnet::split_of(seq.name), int(seq.frames.size()), seq.scored_frames(), {}, 0xcbf29ce484222325ull};
    Detector detector(dev, params);
    detect.apply_roi(detector);
    std::vector<cv::Ptr<cv::BackgroundSubtractor>> subtractors;
    if (anchors)
      for (const auto& a : kAnchors) subtractors.push_back(a.make());
    out.methods.resize(1 + subtractors.size());
    std::vector<double> seconds(out.methods.size(), 0.0);
    Progress progress(int(seq.frames.size()), !quiet);
    for (const cdnet::Frame& f : seq.frames) {
      if (stop.received()) progress.done();
      stop.throw_if_received();
      const cv::Mat frame = read(f.input, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      const HostImage img = to_host(frame);
      auto t0 = Clock::now();
      const Detection d = detector.detect(img.view());
      const HostImage full = d.scale == 1 ? HostImage() : full_frame_mask(d, img.desc);
      const HostImage& mask = d.scale == 1 ? d.mask : full;  // no copy at full resolution
      seconds[0] += std::chrono::duration<double>(Clock::now() - t0).count();
      std::vector<cv::Mat> anchor_masks(subtractors.size());
      for (std::size_t a = 0; a < subtractors.size(); ++a) {
        t0 = Clock::now();
        subtractors[a]->apply(frame, anchor_masks[a]);
        seconds[a + 1] += std::chrono::duration<double>(Clock::now() - t0).count();
      }
      if (f.scored) {
        const HostImage gt = to_host(read(f.groundtruth, cv::IMREAD_GRAYSCALE));
        if (!(gt.desc.width == img.desc.width && gt.desc.height == img.desc.height) || !(seq.roi.desc == gt.desc))
          throw Error(ErrorKind::io, fmt::format("{}: ground truth {} or ROI {} differs from the frame {}", f.groundtruth.string(),
                                                 to_string(gt.desc), to_string(seq.roi.desc), to_string(img.desc)));
        out.methods[0].counts.add(mask.view(), gt.view(), seq.roi.view());
        add_digest(out.mask_digest, mask.view());
        for (std::size_t a = 0; a < subtractors.size(); ++a) {
          const cv::Mat binary = anchor_masks[a] > 200;
          out.methods[a + 1].counts.add(ConstImageView{binary.ptr<std::uint8_t>(0), gt.desc, std::size_t(binary.step)}, gt.view(),
                                        seq.roi.view());
        }
      }
      progress.tick(seq.name);
    }
    progress.done();
    for (std::size_t m = 0; m < out.methods.size(); ++m) out.methods[m].ms_per_frame = 1000.0 * seconds[m] / double(seq.frames.size());
    return out;
  }

  void run() const {
    const auto wanted = otb::parse_split(split);
    if (!wanted) throw Error(ErrorKind::invalid_argument, "--split: expected all, tuning or validation, got '" + split + "'");
    const DetectorParams p = params();
    std::vector<cdnet::Sequence> sequences;
    for (const auto& r : roots) {
      cdnet::Sequence seq = cdnet::open_sequence(r);
      if (*wanted != otb::Split::all && cdnet::split_of(seq.name) != *wanted) {
        spdlog::info("{}: not in the {} split, left out", seq.name, otb::to_string(*wanted));
        continue;
      }
      sequences.push_back(std::move(seq));
    }
    if (sequences.empty()) throw Error(ErrorKind::invalid_argument, "no sequence of the " + split + " split among the folders given");
    // Every output is checked writable before the first frame: a bad path fails now, not after the run.
    check_output_folder(json, "--json");
    check_output_folder(markdown_file, "--markdown");
    auto dev = device.open();
    DetectionReport report;
    report.methods.push_back("aquavis " + std::string(p.background.method == BackgroundMethod::gbm ? "gbm" : "gmm"));
    if (anchors)
      for (const auto& a : kAnchors) report.methods.push_back(a.name);
    report.setup = fmt::format("{}, {} backend; aquavis {}", grey ? "grey" : "colour", to_string(dev->info().backend), describe(p));
    const StopSignals stop;  // Ctrl-C: the sequences finished so far are reported, no report file written
    int interrupted = 0;
    for (const auto& seq : sequences) {
      try {
        report.sequences.push_back(score(seq, *dev, p, stop));
      } catch (const Interrupted& e) {
        interrupted = e.signal;
        break;
      }
    }
    if (interrupted) {
      spdlog::warn("{}: stopping after {} of {} sequences; the report below covers those, no --json, --markdown or --plot is written",
                   StopSignals::name(interrupted), report.sequences.size(), sequences.size());
      if (!report.sequences.empty()) print_report(report);
      throw ExitStatus{128 + interrupted};
    }
    print_report(report);
    std::fflush(stdout);  // the report before the log lines on stderr
    if (!json.empty()) {
      write_text_file(json, json_text(to_json(report), 2) + "\n", "--json");
      spdlog::info("scores written to {}", json);
    }
    if (!markdown_file.empty()) {
      write_text_file(markdown_file, markdown(report), "--markdown");
      spdlog::info("markdown written to {}", markdown_file);
    }
    if (!plot.empty()) {
      write_f_plot(plot, report);
      spdlog::info("plot written to {}", plot);
    }
  }
};

}  // namespace

void add_eval_detect_command(CLI::App& eval) {
  auto state = std::make_shared<EvalDetectCommand>();
  auto* cmd = eval.add_subcommand("detect", "CDnet 2014 recall, precision, F-measure and PWC over one or more sequences");
  cmd->add_option("CDNET_DIR", state->roots, "CDnet-layout sequences: input/, groundtruth/, ROI.bmp and temporalROI.txt (both optional)")
      ->required();
  cmd->add_flag("--grey", state->grey, "detect on grey frames (default: colour)");
  cmd->add_flag("--anchors", state->anchors, "also run OpenCV's MOG, MOG2, KNN, CNT and GSOC (their defaults) on the same frames");
  cmd->add_option("--split", state->split, "score only the sequences of this set of the shared split: all, tuning or validation")
      ->capture_default_str();
  cmd->add_option("--set", state->sets, "KEY=VALUE: any configuration key (repeatable), e.g. --set detect.background.min_sigma=6");
  cmd->add_option("--json", state->json, "write every score, per sequence and per mean, as JSON");
  cmd->add_option("--markdown", state->markdown_file, "write the F per sequence and the means as markdown tables");
  cmd->add_option("--plot", state->plot, "write a bar plot (PNG) of F per sequence and method");
  cmd->add_flag("-q,--quiet", state->quiet, "no progress line");
  state->detect.add_to(*cmd, DetectOptions::standalone_defaults());
  state->device.add_to(*cmd);
  cmd->callback([state] { state->run(); });
}

}  // namespace aquavis::cli
