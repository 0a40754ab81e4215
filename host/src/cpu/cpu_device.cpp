// The CPU backend: images in host memory, work done when it is recorded (the stream is synchronous).
#include <cstring>
#include <fstream>
#include <thread>

#include "../core/backends.hpp"
#include "aquavis/error.hpp"
#include "cpu_background.hpp"
#include "cpu_downscale.hpp"
#include "cpu_msrcr.hpp"
#include "cpu_regions.hpp"
#include "cpu_siam.hpp"
#include "cpu_threads.hpp"

namespace aquavis {
namespace {

class CpuImage final : public DeviceImage {
 public:
  explicit CpuImage(const ImageDesc& d) : DeviceImage(d), pixels(d) {}
  HostImage pixels;
};

class CpuStream final : public Stream {
 public:
  void submit() override {}
  void wait(std::chrono::milliseconds) override {}
  std::vector<DispatchTiming> timings() const override { return {}; }
};

CpuImage& as_cpu(DeviceImage& image) {
  auto* p = dynamic_cast<CpuImage*>(&image);
  if (!p) throw Error(ErrorKind::invalid_argument, "image belongs to another device than the CPU backend");
  return *p;
}
const CpuImage& as_cpu(const DeviceImage& image) { return as_cpu(const_cast<DeviceImage&>(image)); }
ConstImageView pixels_of(const DeviceImage& image) { return as_cpu(image).pixels.view(); }

void copy_rows(ConstImageView src, ImageView dst) {
  const std::size_t row = src.desc.row_bytes();
  for (int y = 0; y < src.desc.height; ++y) std::memcpy(dst.row(y), src.row(y), row);
}

class CpuMsrcr final : public Msrcr {
 public:
  CpuMsrcr(const MsrcrParams& params, const ImageDesc& input)
      : runner_(reference::plan_msrcr(params, input.width, input.height, input.channels)) {
    if (input.format != PixelFormat::u8) throw Error(ErrorKind::invalid_argument, "MSRCR input must be 8-bit");
  }
  void enqueue(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    check_images(src, dst);
    runner_.run(as_cpu(src).pixels.view(), as_cpu(dst).pixels.view());
  }
  void enqueue_read_intermediates(Stream&, std::vector<float>& blurred, std::vector<float>& retinex,
                                  std::vector<std::uint32_t>& bounds) override {
    blurred = runner_.blurred();
    retinex = runner_.retinex();
    bounds = runner_.bounds();
  }
  ImageDesc input_desc() const override { return runner_.plan().input_desc(); }
  ImageDesc output_desc() const override { return runner_.plan().output_desc(); }

 private:
  cpu::MsrcrRunner runner_;
};

class CpuBackgroundModel final : public BackgroundModel {
 public:
  CpuBackgroundModel(const BackgroundParams& params, const ImageDesc& frame) : runner_(params, frame) {}
  void enqueue(Stream&, const DeviceImage& frame, DeviceImage& mask) override {
    const ImageDesc mask_desc{frame_desc().width, frame_desc().height, 1, PixelFormat::u8};
    if (!(frame.desc() == frame_desc()) || !(mask.desc() == mask_desc))
      throw Error(ErrorKind::invalid_argument, "background images are " + to_string(frame.desc()) + " -> " +
                                                   to_string(mask.desc()) + ", the model expects " + to_string(frame_desc()) +
                                                   " -> " + to_string(mask_desc));
    runner_.run(as_cpu(frame).pixels.view(), as_cpu(mask).pixels.view());
  }
  void enqueue_read_state(Stream&, reference::BackgroundState& state) override { state = runner_.state(); }
  void write_state(Stream&, const reference::BackgroundState& state) override {
    reference::check_background_state_fits(state, frame_desc(), runner_.state().components);
    runner_.state() = state;
  }
  void set_learning_rate(float rate) override { runner_.set_learning_rate(rate); }
  long long frames_learned() const override { return runner_.state().frames; }
  void restart_learning() override { runner_.state().frames = 0; }
  ImageDesc frame_desc() const override {
    const auto& s = runner_.state();
    return {s.width, s.height, s.channels, PixelFormat::u8};
  }

 private:
  cpu::BackgroundRunner runner_;
};

class CpuMaskRegions final : public MaskRegions {
 public:
  CpuMaskRegions(const RegionParams& params, const ImageDesc& mask) : runner_(params, mask) {}
  void enqueue(Stream&, DeviceImage& mask, const DeviceImage* roi) override {
    if (roi) {
      const ConstImageView roi_view = as_cpu(*roi).pixels.view();
      runner_.run(as_cpu(mask).pixels.view(), &roi_view);
    } else {
      runner_.run(as_cpu(mask).pixels.view(), nullptr);
    }
  }
  RegionList collect(Stream&) override { return runner_.last(); }
  ImageDesc mask_desc() const override { return runner_.mask_desc(); }

 private:
  cpu::MaskRegionsRunner runner_;
};

class CpuDownscale final : public Downscale {
 public:
  CpuDownscale(const ImageDesc& input, int factor) : runner_(input, factor) {}
  void enqueue(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    runner_.run(as_cpu(src).pixels.view(), as_cpu(dst).pixels.view());
  }
  ImageDesc input_desc() const override { return runner_.input_desc(); }
  ImageDesc output_desc() const override { return runner_.output_desc(); }

 private:
  cpu::DownscaleRunner runner_;
};

// The reference itself: one frame is ~0.5 ms at 320x240 on one core (~570 samples x 100 features).
class CpuFctScorer final : public FctScorer {
 public:
  CpuFctScorer(reference::fct::FrameSetup setup, int channels) : setup_(std::move(setup)), channels_(channels) {
    if (channels != 1 && channels != 3)
      throw Error(ErrorKind::invalid_argument, "FCT frames have 1 or 3 channels, got " + std::to_string(channels));
  }
  void enqueue(Stream&, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
               const reference::fct::FrameInput& input) override {
    const ImageDesc want{setup_.frame_width, setup_.frame_height, channels_, PixelFormat::u8};
    if (!(frame.desc() == want))
      throw Error(ErrorKind::invalid_argument, "FCT planned for " + to_string(want) + " frames got " + to_string(frame.desc()));
    last_ = reference::fct::run_frame(setup_, reference::fct::integral_image(as_cpu(frame).pixels.view()), terms, input);
  }
  reference::fct::FrameResult collect() override { return last_; }
  const reference::fct::FrameSetup& setup() const override { return setup_; }

 private:
  reference::fct::FrameSetup setup_;
  int channels_;
  reference::fct::FrameResult last_;
};

std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      auto pos = line.find(':');
      if (pos != std::string::npos) return line.substr(pos + 2);
    }
  return "host CPU";
}

class CpuDevice final : public Device {
 public:
  CpuDevice() {
    info_.backend = Backend::cpu;
    info_.index = 0;
    info_.name = cpu_model_name();
    info_.vendor = "host";
    info_.driver = "aquavis C++ (oneTBB, " + std::to_string(cpu::cpu_threads()) + " threads)";
    info_.software = true;
    info_.compute_units = std::thread::hardware_concurrency();
  }
  const DeviceInfo& info() const override { return info_; }
  std::unique_ptr<Stream> create_stream() override { return std::make_unique<CpuStream>(); }
  std::unique_ptr<DeviceImage> create_image(const ImageDesc& desc) override {
    check_view(ConstImageView{reinterpret_cast<const std::uint8_t*>(1), desc, desc.row_bytes()}, "device image");
    return std::make_unique<CpuImage>(desc);
  }
  void upload(Stream&, ConstImageView src, DeviceImage& dst) override {
    check_view(src, "upload source");
    if (!(src.desc == dst.desc()))
      throw Error(ErrorKind::invalid_argument, "upload of " + to_string(src.desc) + " into " + to_string(dst.desc()));
    copy_rows(src, as_cpu(dst).pixels.view());
  }
  void download(Stream&, const DeviceImage& src, ImageView dst) override {
    check_view(dst, "download target");
    if (!(dst.desc == src.desc()))
      throw Error(ErrorKind::invalid_argument, "download of " + to_string(src.desc()) + " into " + to_string(dst.desc));
    copy_rows(as_cpu(src).pixels.view(), dst);
  }
  std::unique_ptr<Msrcr> create_msrcr(const MsrcrParams& params, const ImageDesc& input) override {
    return std::make_unique<CpuMsrcr>(params, input);
  }
  std::unique_ptr<BackgroundModel> create_background_model(const BackgroundParams& params, const ImageDesc& frame) override {
    return std::make_unique<CpuBackgroundModel>(params, frame);
  }
  std::unique_ptr<MaskRegions> create_mask_regions(const RegionParams& params, const ImageDesc& mask) override {
    return std::make_unique<CpuMaskRegions>(params, mask);
  }
  std::unique_ptr<Downscale> create_downscale(const ImageDesc& input, int factor) override {
    return std::make_unique<CpuDownscale>(input, factor);
  }
  std::unique_ptr<FctScorer> create_fct_scorer(const reference::fct::FrameSetup& setup, int channels) override {
    return std::make_unique<CpuFctScorer>(setup, channels);
  }
  std::unique_ptr<DeviceTensor> create_tensor(const reference::TensorShape& shape) override {
    if (shape.count < 1 || shape.channels < 1 || shape.height < 1 || shape.width < 1)
      throw Error(ErrorKind::invalid_argument, "tensor shape " + to_string(shape) + " has an empty dimension");
    return std::make_unique<CpuTensor>(shape);
  }
  void upload_tensor(Stream&, const float* src, DeviceTensor& dst) override {
    std::vector<float>& v = as_cpu(dst).values;
    std::copy(src, src + v.size(), v.begin());
  }
  void download_tensor(Stream&, const DeviceTensor& src, float* dst) override {
    const std::vector<float>& v = as_cpu(src).values;
    std::copy(v.begin(), v.end(), dst);
  }
  std::unique_ptr<CrossCorrelation> create_xcorr(const reference::XCorrPlan& plan) override { return make_cpu_xcorr(plan); }
  std::unique_ptr<SiamFeatures> create_siam_features(const ImageDesc& frame, int cells, int max_crops) override {
    return make_cpu_siam_features(frame, cells, max_crops, pixels_of);
  }

 private:
  DeviceInfo info_;
};

}  // namespace

std::vector<DeviceInfo> cpu_devices() { return {CpuDevice().info()}; }
std::unique_ptr<Device> open_cpu_device(int index) {
  if (index != 0) throw Error(ErrorKind::backend_unavailable, "the cpu backend has one device, 0");
  return std::make_unique<CpuDevice>();
}

}  // namespace aquavis
