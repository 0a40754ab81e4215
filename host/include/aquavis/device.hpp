// The device layer: one small interface, three implementations (CPU, Vulkan, OpenCL), chosen at run time.
// The caller owns the Device; images, streams and ops it creates must not outlive it.
#pragma once
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/background_params.hpp"
#include "aquavis/image.hpp"
#include "aquavis/msrcr_params.hpp"
#include "aquavis/reference/fct.hpp"
#include "aquavis/reference/regions.hpp"
#include "aquavis/reference/siam_features.hpp"
#include "aquavis/reference/xcorr.hpp"
#include "aquavis/region_params.hpp"

namespace aquavis {

enum class Backend { cpu, vulkan, opencl };
std::string_view to_string(Backend backend);
std::optional<Backend> parse_backend(std::string_view name);

struct DeviceInfo {
  Backend backend = Backend::cpu;
  int index = 0;                  // index among the devices of its backend (--device N)
  std::string name;
  std::string vendor;
  std::string driver;             // driver name and version
  std::string api_version;        // Vulkan or OpenCL version the device offers
  bool software = false;          // a CPU-emulated device (lavapipe, PoCL, the CPU backend)
  bool gpu = false;               // a hardware GPU
  std::uint64_t memory_bytes = 0;
  std::uint64_t max_allocation_bytes = 0;
  std::uint32_t max_workgroup_size = 0;
  std::uint32_t compute_units = 0;
  std::uint32_t subgroup_size = 0;  // 0 when unknown; never assumed by kernels
  double timestamp_period_ns = 0;   // Vulkan: ns per timestamp tick
};

// A device-resident image: tightly packed rows; its layout is the backend's business.
class DeviceImage {
 public:
  virtual ~DeviceImage() = default;
  const ImageDesc& desc() const { return desc_; }

 protected:
  explicit DeviceImage(const ImageDesc& desc) : desc_(desc) {}

 private:
  ImageDesc desc_;
};

struct DispatchTiming {
  std::string name;  // kernel or transfer name
  double ms = 0;     // device time from timestamps / profiling events
};

// A queue of recorded work. Everything recorded between two submit() calls goes to the device at once
// (Vulkan: one command buffer, one vkQueueSubmit). wait() throws Error(timeout) when it expires.
class Stream {
 public:
  virtual ~Stream() = default;
  virtual void submit() = 0;
  virtual void wait(std::chrono::milliseconds timeout) = 0;
  // Device time of each recorded step of the last completed submission (empty on the CPU backend).
  virtual std::vector<DispatchTiming> timings() const = 0;
  void finish(std::chrono::milliseconds timeout = std::chrono::seconds(30)) { submit(); wait(timeout); }
};

// Multi-scale retinex with colour restoration, planned for one input size; see reference/msrcr.hpp.
class Msrcr {
 public:
  virtual ~Msrcr() = default;
  // Records the enhancement of src (the plan's input desc) into dst (its output desc).
  virtual void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;
  // Records downloads of the float intermediates of the last enqueue, valid after stream.wait():
  // blurred planes [c][s][y][x], retinex values [c][y][x], balance bounds [c][lo,hi].
  virtual void enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                          std::vector<std::uint32_t>& bounds) = 0;
  virtual ImageDesc input_desc() const = 0;
  virtual ImageDesc output_desc() const = 0;

 protected:
  // Throws Error(invalid_argument) naming both sides when src/dst do not have the planned descs.
  void check_images(const DeviceImage& src, const DeviceImage& dst) const;
};

namespace reference {
struct BackgroundState;
}

// A per-pixel background model (GMM or GBM, see reference/background.hpp) for one frame size. Its state
// lives on the device and is never copied back per frame; read_state/write_state are for tests and for
// moving a model between devices.
class BackgroundModel {
 public:
  virtual ~BackgroundModel() = default;
  // Records the update of the model with `frame` and the classification into `mask` (w x h x 1 u8,
  // 255 = foreground). The frame's learning rate is fixed when this is called.
  virtual void enqueue(Stream& stream, const DeviceImage& frame, DeviceImage& mask) = 0;
  // Records the download of the model into `state` (resized), valid after stream.wait().
  virtual void enqueue_read_state(Stream& stream, reference::BackgroundState& state) = 0;
  // Replaces the model with `state` (same size, channels and components), uploaded before the next update.
  virtual void write_state(Stream& stream, const reference::BackgroundState& state) = 0;
  // < 0: automatic (1 / min(n, history)); 0: frozen; > 0: fixed. Applies from the next enqueue.
  virtual void set_learning_rate(float rate) = 0;
  virtual long long frames_learned() const = 0;
  // Starts the warm-start schedule again (alpha = 1 / min(n, history) from n = 1): the next frame that
  // learns replaces the model. For the global-change guard; no effect on a fixed or frozen rate.
  virtual void restart_learning() = 0;
  virtual ImageDesc frame_desc() const = 0;
};

// The regions one MaskRegions::enqueue found, as reference::connected_regions gives them.
struct RegionList {
  std::vector<reference::Region> regions;  // area >= min_area, canonical labels, sorted by label
  std::int64_t foreground_pixels = 0;      // 255 pixels after morphology (dropped regions included)
};

// Post-processing of a foreground mask on the device: mask &= roi (when given), the 3x3 morphology passes
// of RegionParams (the result replaces the mask), 8-connected labelling and per-region area, bounding
// box and centroid. Only the region records come back, not the labels.
class MaskRegions {
 public:
  virtual ~MaskRegions() = default;
  // `mask` and `roi` (255 inside, 0 outside) are mask_desc() images; `roi` may be null.
  virtual void enqueue(Stream& stream, DeviceImage& mask, const DeviceImage* roi) = 0;
  // After stream.wait(): the regions of the last enqueue. When they outnumbered the records the download
  // held, this records a larger download on `stream` and waits for it.
  virtual RegionList collect(Stream& stream) = 0;
  virtual ImageDesc mask_desc() const = 0;
};

// Area-mean downscaling by an integer factor (reference::downscale_area): the reduced-frame detection mode.
class Downscale {
 public:
  virtual ~Downscale() = default;
  virtual void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;
  virtual ImageDesc input_desc() const = 0;
  virtual ImageDesc output_desc() const = 0;
};

// One frame of the Fast Compressive Tracker on the device (reference::fct::run_frame): the frame's 32-bit
// integral image, the coarse and the fine search (every candidate's features and naive-Bayes score, and
// the argmax), then the training features at the best position -- one submission, nothing back to the
// host in between.
class FctScorer {
 public:
  virtual ~FctScorer() = default;
  // `frame` is the planned size, 8-bit grey or B,G,R. `terms` may be empty when input.search is false.
  virtual void enqueue(Stream& stream, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
                       const reference::fct::FrameInput& input) = 0;
  // After stream.wait(): the result of the last enqueue.
  virtual reference::fct::FrameResult collect() = 0;
  virtual const reference::fct::FrameSetup& setup() const = 0;
};

// A float tensor [count][channels][height][width] in device memory: feature maps, correlation kernels
// and responses of the Siamese tracker, passed between its ops without a trip to the host.
class DeviceTensor {
 public:
  virtual ~DeviceTensor() = default;
  const reference::TensorShape& shape() const { return shape_; }

 protected:
  explicit DeviceTensor(const reference::TensorShape& shape) : shape_(shape) {}

 private:
  reference::TensorShape shape_;
};

// Batched cross-correlation of template maps with search maps (reference::cross_correlate), planned for
// one set of shapes: depthwise or up-channel, one template per search map or one shared by all.
class CrossCorrelation {
 public:
  virtual ~CrossCorrelation() = default;
  // `templ`, `search`, `out` have the plan's template_shape(), search_shape() and output_shape().
  virtual void enqueue(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) = 0;
  virtual const reference::XCorrPlan& plan() const = 0;

 protected:
  // Throws Error(invalid_argument) naming the tensor whose shape is not the plan's.
  void check_tensors(const DeviceTensor& templ, const DeviceTensor& search, const DeviceTensor& out) const;
};

// The Siamese tracker's hand-made feature maps of crops of a frame (reference::siam::crop_features).
class SiamFeatures {
 public:
  virtual ~SiamFeatures() = default;
  // Records the maps of `crops` (1..max_crops()) of `frame` (frame_desc()) into the first crops.size()
  // maps of `out`, a {count >= crops.size(), AQV_SIAM_CHANNELS, cells(), cells()} tensor.
  virtual void enqueue(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
                       reference::siam::FillColour fill, DeviceTensor& out) = 0;
  virtual ImageDesc frame_desc() const = 0;
  virtual int cells() const = 0;
  virtual int max_crops() const = 0;

 protected:
  // Throws Error(invalid_argument) for a frame of another desc, too many or no crops, or a wrong `out`.
  void check_call(const DeviceImage& frame, std::size_t crops, const DeviceTensor& out) const;
};

class Device {
 public:
  virtual ~Device() = default;
  virtual const DeviceInfo& info() const = 0;
  virtual std::unique_ptr<Stream> create_stream() = 0;
  virtual std::unique_ptr<DeviceImage> create_image(const ImageDesc& desc) = 0;
  // Reads `src` now (the caller may reuse it at once) and records the copy to `dst`.
  virtual void upload(Stream& stream, ConstImageView src, DeviceImage& dst) = 0;
  // Records the copy of `src`; `dst` holds the pixels after stream.wait() returns and must stay alive.
  virtual void download(Stream& stream, const DeviceImage& src, ImageView dst) = 0;
  virtual std::unique_ptr<Msrcr> create_msrcr(const MsrcrParams& params, const ImageDesc& input) = 0;
  virtual std::unique_ptr<BackgroundModel> create_background_model(const BackgroundParams& params, const ImageDesc& frame) = 0;
  virtual std::unique_ptr<MaskRegions> create_mask_regions(const RegionParams& params, const ImageDesc& mask) = 0;
  virtual std::unique_ptr<Downscale> create_downscale(const ImageDesc& input, int factor) = 0;
  // `channels` of the frames (1 or 3); the frame size and the target's size are in `setup`.
  virtual std::unique_ptr<FctScorer> create_fct_scorer(const reference::fct::FrameSetup& setup, int channels) = 0;
  virtual std::unique_ptr<DeviceTensor> create_tensor(const reference::TensorShape& shape) = 0;
  // Reads shape().elements() floats from `src` now and records the copy into `dst`.
  virtual void upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) = 0;
  // Records the copy of `src` into `dst` (shape().elements() floats), valid after stream.wait().
  virtual void download_tensor(Stream& stream, const DeviceTensor& src, float* dst) = 0;
  virtual std::unique_ptr<CrossCorrelation> create_xcorr(const reference::XCorrPlan& plan) = 0;
  // `frame` is 8-bit grey or B,G,R; cells per side of every crop's maps; at most max_crops crops a call.
  virtual std::unique_ptr<SiamFeatures> create_siam_features(const ImageDesc& frame, int cells, int max_crops) = 0;
};

// Every device of every backend; backends that fail to load add a line to `problems` instead.
std::vector<DeviceInfo> enumerate_devices(std::vector<std::string>* problems = nullptr);
std::vector<DeviceInfo> enumerate_devices(Backend backend);
// Throws Error(backend_unavailable) naming the backend and index when there is no such device.
std::unique_ptr<Device> open_device(Backend backend, int index = 0);

// The default choice: a hardware GPU through Vulkan, else through OpenCL, else the CPU backend.
struct DefaultDevice {
  std::unique_ptr<Device> device;
  std::string reason;  // one line saying what was taken and why
};
DefaultDevice open_default_device();

std::string describe(const DeviceInfo& info);  // one line: backend, index, name, kind, key limits

}  // namespace aquavis
