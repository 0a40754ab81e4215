// The OpenCL backend's device, stream and image classes (internal to host/src/opencl).
//
// Devices: every device of every platform (OpenCL 1.2 C API), one context each. Streams: in-order queues
// with profiling; submit() flushes, wait() polls the last event (woken early by an event callback) until
// its deadline. Images: buffers of desc.bytes() rounded up to 4, rows tightly packed; uploads copy the
// caller's rows into staging memory at once, downloads read straight into the caller's rows (a rect read
// when they are padded). Tensors: buffers of shape.elements() floats and a zeroed tail of kTensorSlack
// floats (the vectorised xcorr kernels read up to a block past a plane's end); uploads are staged like
// images, downloads read straight into the caller's floats. Options: DeviceOptions::cache_dir (program
// binaries, see cl_program_cache.hpp); DeviceOptions::opencl_tuning overrides the per-device work shapes for
// measurements and tests, e.g. "vec=1,unroll=1,fused=0,parts=0,sweeps=0" runs the GPU code path on a CPU device.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "aquavis/device.hpp"
#include "aquavis/op_table.hpp"
#include "cl_common.hpp"
#include "cl_program_cache.hpp"

namespace aquavis::opencl {

class ClDevice;

// Work-group shapes and vector widths chosen per device (see ClDevice::ClDevice).
struct Tuning {
  int vec = 1;                       // lanes per work-item: adjacent columns (box passes), pixels or outputs
                                     // (xcorr); 1 also selects the GPU-shaped FCT, xcorr and siam kernels
  int unroll = 1;                    // vectors per work-item in the box passes and xcorr (independent sums)
  bool fused_transpose = false;      // the last box pass writes transposed (no box_transpose dispatches)
  int hist_parts = 0;                // 0: global atomics; P: P partial histograms, one work-item each
  std::size_t box_local = 64;        // work-items per work-group in the box passes
  std::size_t pixel_local[2] = {64, 4};  // work-group of the per-pixel kernels (lane groups x rows)
  int tile = 16;                     // transpose tile side; xcorr output tile side (GPU path)
  int bounds_wg = 256;               // bounds kernel work-group size (power of two)
  bool sgm_sweeps = false;           // stereo paths as two row-by-row sweeps (CPU devices) instead of one
                                     // work-item per path line (cl_stereo.cpp)
};

class ClImage final : public DeviceImage {
 public:
  ClImage(const ClDevice& owner, const ImageDesc& desc, MemHandle mem) : DeviceImage(desc), owner_(&owner), mem_(std::move(mem)) {}
  const ClDevice* owner() const { return owner_; }
  cl_mem mem() const { return mem_.get(); }
  // A host staging buffer for an upload; reused when no stream still holds the previous one.
  std::shared_ptr<std::vector<std::uint8_t>> upload_staging();

 private:
  const ClDevice* owner_;
  MemHandle mem_;
  std::shared_ptr<std::vector<std::uint8_t>> staging_;
};

// Floats allocated (zeroed) after a tensor's elements: vector loads of the last output block may run past
// the end of the last search plane by less than a block (AQV_VEC x AQV_XCORR_UNROLL <= 16 x 8 floats).
constexpr std::size_t kTensorSlack = 128;

class ClTensor final : public DeviceTensor {
 public:
  ClTensor(const ClDevice& owner, const reference::TensorShape& shape, MemHandle mem)
      : DeviceTensor(shape), owner_(&owner), mem_(std::move(mem)) {}
  const ClDevice* owner() const { return owner_; }
  cl_mem mem() const { return mem_.get(); }
  std::size_t elements() const { return std::size_t(shape().elements()); }
  // A host staging buffer for an upload; reused when no stream still holds the previous one.
  std::shared_ptr<std::vector<float>> upload_staging();

 private:
  const ClDevice* owner_;
  MemHandle mem_;
  std::shared_ptr<std::vector<float>> staging_;
};

class ClStream final : public Stream {
 public:
  ClStream(ClDevice& owner, QueueHandle queue);
  ~ClStream() override;
  void submit() override;
  void wait(std::chrono::milliseconds timeout) override;
  std::vector<DispatchTiming> timings() const override { return timings_; }

  ClDevice* owner() const { return owner_; }
  cl_command_queue queue() const { return queue_.get(); }
  // Records the event of a command just enqueued on queue() under a step name; adopts the reference.
  void record(std::string name, cl_event event);
  // Enqueues `kernel` (its arguments set) over `global` work-items in work-groups of `local` (null: the
  // driver's choice) and records it under the step name `name`, which a failure names.
  void dispatch(const char* name, cl_kernel kernel, cl_uint dims, const std::size_t* global, const std::size_t* local);
  // Keeps `object` alive until the commands recorded so far have completed.
  void keep_alive(std::shared_ptr<void> object);

 private:
  struct Batch {
    std::vector<std::pair<std::string, EventHandle>> steps;
    std::vector<std::shared_ptr<void>> keep;
  };
  struct Waiter {
    std::mutex mutex;
    std::condition_variable cv;
    bool signalled = false;
  };
  void complete(Batch& batch);  // after its last event completed: timings, release
  void drain() noexcept;        // before an error leaves wait() or dispatch(): no command still writes host memory

  ClDevice* owner_;
  QueueHandle queue_;
  Batch recording_;
  std::deque<Batch> submitted_;
  std::vector<DispatchTiming> timings_;
  std::shared_ptr<Waiter> waiter_ = std::make_shared<Waiter>();
};

class ClDevice final : public Device {
 public:
  ClDevice(cl_platform_id platform, cl_device_id device, DeviceInfo info, const DeviceOptions& options);
  const DeviceInfo& info() const override { return info_; }
  std::unique_ptr<Stream> create_stream() override;
  const OpTable& op_table() const override;

  cl_context context() const { return context_.get(); }
  cl_device_id device_id() const { return device_; }
  const Tuning& tuning() const { return tuning_; }
  // The program of kernels/opencl/<name>.cl built with `options` (cached per device and on disk; the
  // cache is shared by threads). The program lives as long as the device.
  cl_program program(const std::string& name, const std::string& options);
  // A new kernel object `name` of `program`, for one op: an op owns its kernels, since the arguments set
  // on a cl_kernel are shared by everyone who holds it.
  KernelHandle create_kernel(cl_program program, const char* name) const;
  // CL_KERNEL_WORK_GROUP_SIZE of `kernel` on this device (at least 1): the largest work-group it runs in.
  std::size_t max_work_group(cl_kernel kernel) const;

  ClStream& stream_of(Stream& stream) const;  // throws Error(invalid_argument) for another device's stream
  const ClImage& image_of(const DeviceImage& image, const char* what) const;
  const ClTensor& tensor_of(const DeviceTensor& tensor, const char* what) const;
  std::size_t max_allocation() const { return std::size_t(info_.max_allocation_bytes); }

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override;
  void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) override;
  void record_download(Stream& stream, const DeviceImage& src, ImageView dst) override;
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override;
  void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) override;
  void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) override;

 private:
  DeviceInfo info_;
  cl_device_id device_;
  ContextHandle context_;
  ProgramTarget target_;
  Tuning tuning_;
  std::mutex programs_mutex_;  // guards programs_ (ops are created on any thread)
  std::map<std::string, ProgramHandle> programs_;
};

// Halves local[1], then local[0], until local[0] x local[1] work-items fit `limit` (a 2-D work-group
// shaped by the tuning, fitted to the kernels' max_work_group).
void fit_work_group(std::size_t (&local)[2], std::size_t limit);

// The op makers, one per family (cl_ops.cpp; each defined in its family's cl_<family>.cpp).
const OpTable& op_table();

}  // namespace aquavis::opencl
