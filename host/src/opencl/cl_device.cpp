// The OpenCL backend: devices of every platform, in-order profiling queues as streams, buffers as images.
#include "cl_device.hpp"


#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "../core/backends.hpp"
#include "aquavis/kernels.hpp"

namespace aquavis {
namespace opencl {
namespace {

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Images

std::shared_ptr<std::vector<std::uint8_t>> ClImage::upload_staging() {
  if (!staging_ || staging_.use_count() > 1) staging_ = std::make_shared<std::vector<std::uint8_t>>(desc().bytes());
  return staging_;
}

std::shared_ptr<std::vector<float>> ClTensor::upload_staging() {
  if (!staging_ || staging_.use_count() > 1) staging_ = std::make_shared<std::vector<float>>(elements());
  return staging_;
}

// ---------------------------------------------------------------------------------------------------------
// Streams

namespace {
struct WaiterRef {
  std::shared_ptr<void> keep;
  std::mutex* mutex;
  std::condition_variable* cv;
  bool* signalled;
};
void CL_CALLBACK on_complete(cl_event, cl_int, void* user) {
  auto* ref = static_cast<WaiterRef*>(user);
  {
    std::lock_guard<std::mutex> lock(*ref->mutex);
    *ref->signalled = true;
  }
  ref->cv->notify_all();
  delete ref;
}
}  // namespace

ClStream::ClStream(ClDevice& owner, QueueHandle queue) : owner_(&owner), queue_(std::move(queue)) {}

ClStream::~ClStream() {
  // Commands still in flight may read staging buffers this stream keeps alive: let them finish first.
  if (queue_) clFinish(queue_.get());
}

void ClStream::record(std::string name, cl_event event) { recording_.steps.emplace_back(std::move(name), EventHandle(event)); }

void ClStream::dispatch(const char* name, cl_kernel kernel, cl_uint dims, const std::size_t* global,
                        const std::size_t* local) {
  cl_event event = nullptr;
  const cl_int rc = fault_injection::fails(fault_injection::Point::submit)
                       ? CL_OUT_OF_RESOURCES
                       : clEnqueueNDRangeKernel(queue_.get(), kernel, dims, nullptr, global, local, 0, nullptr, &event);
  if (rc != CL_SUCCESS) {
    drain();
    throw_cl_error(("clEnqueueNDRangeKernel(" + std::string(name) + ")").c_str(), rc, __FILE__, __LINE__);
  }
  record(name, event);
}

void ClStream::keep_alive(std::shared_ptr<void> object) { recording_.keep.push_back(std::move(object)); }

void ClStream::submit() {
  AQV_CL_CHECK(clFlush(queue_.get()));
  if (recording_.steps.empty() && recording_.keep.empty()) return;
  if (!recording_.steps.empty()) {
    // Wake wait() as soon as the batch's last command completes; wait() also polls, so a driver that
    // never calls back only costs latency.
    auto* ref = new WaiterRef{waiter_, &waiter_->mutex, &waiter_->cv, &waiter_->signalled};
    if (clSetEventCallback(recording_.steps.back().second.get(), CL_COMPLETE, on_complete, ref) != CL_SUCCESS) delete ref;
  }
  submitted_.push_back(std::move(recording_));
  recording_ = Batch{};
}

void ClStream::wait(std::chrono::milliseconds timeout) {
  if (!recording_.steps.empty() || !recording_.keep.empty()) submit();
  if (submitted_.empty()) return;
  cl_event last = nullptr;
  std::size_t pending = 0;
  for (auto it = submitted_.rbegin(); it != submitted_.rend(); ++it) {
    pending += it->steps.size();
    if (!last && !it->steps.empty()) last = it->steps.back().second.get();
  }
  if (last) try {
    using clock = std::chrono::steady_clock;
    const auto deadline = clock::now() + timeout;
    // An injected fault (core/fault_injection.hpp) stands for the poll's result: the call failing, or
    // the deadline passing with the command still running.
    const fault_injection::Effect injected = fault_injection::check(fault_injection::Point::wait);
    for (;;) {
      cl_int status = CL_QUEUED;
      const cl_int polled = injected == fault_injection::Effect::fail
                                ? CL_OUT_OF_RESOURCES
                                : clGetEventInfo(last, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof status, &status, nullptr);
      AQV_CL_CHECK_CODE("clGetEventInfo(CL_EVENT_COMMAND_EXECUTION_STATUS)", polled);
      if (status <= CL_COMPLETE && injected != fault_injection::Effect::timeout) break;  // complete, or failed (negative): reported below
      const auto now = injected == fault_injection::Effect::timeout ? deadline : clock::now();
      if (now >= deadline) {
        // A failed command may keep the rest of the queue from ever completing: report it if so.
        for (const auto& batch : submitted_)
          for (const auto& [name, event] : batch.steps) {
            cl_int st = CL_COMPLETE;
            if (clGetEventInfo(event.get(), CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof st, &st, nullptr) == CL_SUCCESS &&
                st < 0) {
              throw Error(ErrorKind::device, "OpenCL command '" + name + "' on '" + owner_->info().name +
                                                 "' failed: " + cl_error_name(st) + " (" + std::to_string(st) + ")");
            }
          }
        throw Error(ErrorKind::timeout, "OpenCL stream wait (clGetEventInfo CL_EVENT_COMMAND_EXECUTION_STATUS polled) on '" +
                                            owner_->info().name + "' timed out after " +
                                            std::to_string(timeout.count()) + " ms, waiting for " + std::to_string(pending) +
                                            " submitted commands");
      }
      std::unique_lock<std::mutex> lock(waiter_->mutex);
      const auto slice = std::min<clock::duration>(deadline - now, std::chrono::milliseconds(2));
      waiter_->cv.wait_for(lock, slice, [&] { return waiter_->signalled; });
      waiter_->signalled = false;
    }
  } catch (...) {
    drain();
    throw;
  }
  // The queue is in order: the last command's completion means every earlier one has completed.
  std::deque<Batch> done;
  done.swap(submitted_);
  for (auto& batch : done) complete(batch);
}

void ClStream::drain() noexcept {
  // OpenCL cannot cancel a command: one still running may yet write host memory (a download's
  // destination, an op's result buffer) that the caller frees while the error unwinds. Waiting for
  // the queue here makes that memory safe to free; a device that never finishes would block here as
  // it would in the stream's destructor anyway (found by the fault-injection tests: heap corruption
  // after an injected wait timeout).
  (void)clFinish(queue_.get());
}

void ClStream::complete(Batch& batch) {
  if (batch.steps.empty()) return;
  std::vector<DispatchTiming> timings;
  timings.reserve(batch.steps.size());
  for (const auto& [name, event] : batch.steps) {
    cl_int status = CL_COMPLETE;
    AQV_CL_CHECK(clGetEventInfo(event.get(), CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof status, &status, nullptr));
    if (status < 0) {
      throw Error(ErrorKind::device, "OpenCL command '" + name + "' on '" + owner_->info().name + "' failed: " +
                                         cl_error_name(status) + " (" + std::to_string(status) + ")");
    }
    cl_ulong start = 0, end = 0;
    double ms = 0.0;
    if (clGetEventProfilingInfo(event.get(), CL_PROFILING_COMMAND_START, sizeof start, &start, nullptr) == CL_SUCCESS &&
        clGetEventProfilingInfo(event.get(), CL_PROFILING_COMMAND_END, sizeof end, &end, nullptr) == CL_SUCCESS &&
        end >= start)
      ms = double(end - start) * 1e-6;
    timings.push_back({name, ms});
  }
  timings_ = std::move(timings);
}

// ---------------------------------------------------------------------------------------------------------
// Devices

namespace {

// Per-device work shapes. PoCL (and other CPU devices) run a work-group's work-items as a loop on one
// core and vectorise poorly across work-items, so CPU devices get explicit vectors (AQV_VEC lanes of
// adjacent columns or pixels), box passes that write their last output transposed, and per-thread
// partial histograms instead of atomics. GPUs get one column or pixel per work-item, wide work-groups,
// a tiled local-memory transpose and global atomics.
Tuning choose_tuning(cl_device_id device, const DeviceInfo& info, const std::string& overrides) {
  Tuning t;
  const std::size_t max_wg = std::max<std::size_t>(1, info.max_workgroup_size);
  if (info.software) {
    const auto width = device_value<cl_uint>(device, CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT);
    t.vec = int(std::clamp<std::size_t>(floor_pow2(std::max<cl_uint>(width, 1)), 4, 16));
    t.unroll = 4;
    t.fused_transpose = true;
    t.hist_parts = int(std::clamp<std::uint32_t>(info.compute_units, 1, 8));  // each part: C x 256 KiB to clear
    t.box_local = 1;
    t.pixel_local[0] = 8;
    t.pixel_local[1] = 8;
    t.sgm_sweeps = true;
  } else {
    t.vec = 1;
    t.unroll = 1;
    t.fused_transpose = false;
    t.hist_parts = 0;
    t.box_local = 64;
    t.pixel_local[0] = 64;
    t.pixel_local[1] = 4;
  }
  // Developer override for measurements (DeviceOptions::opencl_tuning, AQUAVIS_OPENCL_TUNING):
  // "vec=8,unroll=2,fused=0,parts=0,box=4,px=16,py=4,sweeps=0".
  if (!overrides.empty()) {
    std::stringstream in(overrides);
    for (std::string item; std::getline(in, item, ',');) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = item.substr(0, eq);
      const long value = std::strtol(item.c_str() + eq + 1, nullptr, 10);
      if (value < 0) continue;
      if (key == "vec") t.vec = int(std::clamp<std::size_t>(floor_pow2(std::size_t(std::max(value, 1L))), 1, 16));
      else if (key == "unroll" && value > 0) t.unroll = int(std::min(value, 8L));
      else if (key == "fused") t.fused_transpose = value != 0;
      else if (key == "parts") t.hist_parts = int(std::min(value, 64L));
      else if (key == "box" && value > 0) t.box_local = std::size_t(value);
      else if (key == "px" && value > 0) t.pixel_local[0] = std::size_t(value);
      else if (key == "py" && value > 0) t.pixel_local[1] = std::size_t(value);
      else if (key == "tile" && value > 0) t.tile = int(value);
      else if (key == "bounds" && value > 0) t.bounds_wg = int(floor_pow2(std::size_t(value)));
      else if (key == "sweeps") t.sgm_sweeps = value != 0;
    }
  }
  t.box_local = std::min(t.box_local, max_wg);
  t.pixel_local[0] = std::min(t.pixel_local[0], max_wg);
  t.pixel_local[1] = std::max<std::size_t>(1, std::min(t.pixel_local[1], max_wg / t.pixel_local[0]));
  while (t.tile > 1 && std::size_t(t.tile) * std::size_t(t.tile) > max_wg) t.tile /= 2;
  t.bounds_wg = int(std::min<std::size_t>(std::size_t(t.bounds_wg), floor_pow2(max_wg)));
  return t;
}

}  // namespace

ClDevice::ClDevice(cl_platform_id platform, cl_device_id device, DeviceInfo info, const DeviceOptions& options)
    : info_(std::move(info)), device_(device) {
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(platform), 0};
  cl_int err = CL_SUCCESS;
  context_ = ContextHandle(clCreateContext(props, 1, &device_, nullptr, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateContext", err);
  target_ = ProgramTarget{context_.get(), device_, info_.name, device_string(device_, CL_DRIVER_VERSION), options.cache_dir,
                          options.log ? options.log : LogSink(log_to_spdlog)};
  tuning_ = choose_tuning(device_, info_, options.opencl_tuning);
}

std::unique_ptr<Stream> ClDevice::create_stream() {
  cl_int err = CL_SUCCESS;
  QueueHandle queue(clCreateCommandQueue(context_.get(), device_, CL_QUEUE_PROFILING_ENABLE, &err));
  AQV_CL_CHECK_CODE("clCreateCommandQueue", err);
  return std::make_unique<ClStream>(*this, std::move(queue));
}

const OpTable& ClDevice::op_table() const { return opencl::op_table(); }

std::unique_ptr<DeviceImage> ClDevice::new_image(const ImageDesc& desc) {
  const std::size_t bytes = round_up(desc.bytes(), 4);
  if (bytes > max_allocation())
    throw Error(ErrorKind::invalid_argument, "device image " + to_string(desc) + " needs " + std::to_string(bytes) +
                                                 " bytes, more than the largest allocation of '" + info_.name + "' (" +
                                                 std::to_string(max_allocation()) + ")");
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(context_.get(), CL_MEM_READ_WRITE, bytes, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return std::make_unique<ClImage>(*this, desc, std::move(mem));
}

ClStream& ClDevice::stream_of(Stream& stream) const {
  auto* s = dynamic_cast<ClStream*>(&stream);
  if (!s || s->owner() != this)
    throw Error(ErrorKind::invalid_argument, "the stream belongs to another device than OpenCL device '" + info_.name + "'");
  return *s;
}

const ClImage& ClDevice::image_of(const DeviceImage& image, const char* what) const {
  auto* i = dynamic_cast<const ClImage*>(&image);
  if (!i || i->owner() != this)
    throw Error(ErrorKind::invalid_argument,
                std::string(what) + " belongs to another device than OpenCL device '" + info_.name + "'");
  return *i;
}

void ClDevice::record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) {
  ClStream& s = stream_of(stream);
  auto& image = const_cast<ClImage&>(image_of(dst, "upload target"));
  // Copy the caller's rows now, tightly packed, into staging memory the stream keeps until completion.
  auto staging = image.upload_staging();
  const std::size_t row = src.desc.row_bytes();
  for (int y = 0; y < src.desc.height; ++y) std::memcpy(staging->data() + std::size_t(y) * row, src.row(y), row);
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueWriteBuffer(s.queue(), image.mem(), CL_FALSE, 0, src.desc.bytes(), staging->data(), 0, nullptr, &event));
  s.record("upload", event);
  s.keep_alive(std::move(staging));
}

void ClDevice::record_download(Stream& stream, const DeviceImage& src, ImageView dst) {
  ClStream& s = stream_of(stream);
  const ClImage& image = image_of(src, "download source");
  // Straight into the caller's memory (which must stay alive until wait()); padded rows via a rect read.
  cl_event event = nullptr;
  const std::size_t row = dst.desc.row_bytes();
  if (dst.stride_bytes == row) {
    AQV_CL_CHECK(clEnqueueReadBuffer(s.queue(), image.mem(), CL_FALSE, 0, dst.desc.bytes(), dst.data, 0, nullptr, &event));
  } else {
    const std::size_t origin[3] = {0, 0, 0};
    const std::size_t region[3] = {row, std::size_t(dst.desc.height), 1};
    AQV_CL_CHECK(clEnqueueReadBufferRect(s.queue(), image.mem(), CL_FALSE, origin, origin, region, row, 0,
                                         dst.stride_bytes, 0, dst.data, 0, nullptr, &event));
  }
  s.record("download", event);
}

const ClTensor& ClDevice::tensor_of(const DeviceTensor& tensor, const char* what) const {
  auto* t = dynamic_cast<const ClTensor*>(&tensor);
  if (!t || t->owner() != this)
    throw Error(ErrorKind::invalid_argument,
                std::string(what) + " belongs to another device than OpenCL device '" + info_.name + "'");
  return *t;
}

std::unique_ptr<DeviceTensor> ClDevice::new_tensor(const reference::TensorShape& shape) {
  const long long elements = shape.elements();
  const std::size_t floats = std::size_t(elements) + kTensorSlack;
  if (elements > (1LL << 40) || floats * sizeof(float) > max_allocation())
    throw Error(ErrorKind::invalid_argument, "tensor " + to_string(shape) + " needs " + std::to_string(floats * sizeof(float)) +
                                                 " bytes, more than the largest allocation of '" + info_.name + "' (" +
                                                 std::to_string(max_allocation()) + ")");
  // Zeroed, slack included: the xcorr kernels' tail lanes then compute on zeros, never on stale bits.
  std::vector<float> zeros(floats, 0.0f);
  cl_int err = CL_SUCCESS;
  MemHandle mem(
      create_buffer(context_.get(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, floats * sizeof(float), zeros.data(), &err));
  AQV_CL_CHECK_CODE("clCreateBuffer(tensor)", err);
  return std::make_unique<ClTensor>(*this, shape, std::move(mem));
}

void ClDevice::record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) {
  ClStream& s = stream_of(stream);
  auto& tensor = const_cast<ClTensor&>(tensor_of(dst, "tensor upload target"));
  // Copy the caller's floats now into staging memory the stream keeps until completion.
  auto staging = tensor.upload_staging();
  std::copy(src, src + tensor.elements(), staging->begin());
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueWriteBuffer(s.queue(), tensor.mem(), CL_FALSE, 0, tensor.elements() * sizeof(float), staging->data(), 0,
                                    nullptr, &event));
  s.record("upload_tensor", event);
  s.keep_alive(std::move(staging));
}

void ClDevice::record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) {
  ClStream& s = stream_of(stream);
  const ClTensor& tensor = tensor_of(src, "tensor download source");
  // Straight into the caller's memory, which must stay alive until wait().
  cl_event event = nullptr;
  AQV_CL_CHECK(
      clEnqueueReadBuffer(s.queue(), tensor.mem(), CL_FALSE, 0, tensor.elements() * sizeof(float), dst, 0, nullptr, &event));
  s.record("download_tensor", event);
}

cl_program ClDevice::program(const std::string& name, const std::string& options) {
  const std::string full = "-cl-std=CL1.2 " + options;
  const std::string key = name + '\n' + full;
  // Held while building, so that two threads asking for one program build it once.
  std::lock_guard<std::mutex> lock(programs_mutex_);
  if (auto it = programs_.find(key); it != programs_.end()) return it->second.get();
  const std::string_view source = kernels::opencl_source(name);
  if (source.empty()) throw Error(ErrorKind::device, "no embedded OpenCL kernel source named '" + name + "'");
  ProgramHandle program = build_program(target_, name, source, full);
  return programs_.emplace(key, std::move(program)).first->second.get();
}

KernelHandle ClDevice::create_kernel(cl_program program, const char* name) const {
  cl_int err = CL_SUCCESS;
  KernelHandle kernel(clCreateKernel(program, name, &err));
  if (err != CL_SUCCESS) throw_cl_error(("clCreateKernel(\"" + std::string(name) + "\")").c_str(), err, __FILE__, __LINE__);
  return kernel;
}

std::size_t ClDevice::max_work_group(cl_kernel kernel) const {
  std::size_t max = 0;
  AQV_CL_CHECK(clGetKernelWorkGroupInfo(kernel, device_, CL_KERNEL_WORK_GROUP_SIZE, sizeof max, &max, nullptr));
  return std::max<std::size_t>(1, max);
}

void fit_work_group(std::size_t (&local)[2], std::size_t limit) {
  while (local[0] * local[1] > limit && (local[0] > 1 || local[1] > 1)) {
    if (local[1] > 1) local[1] /= 2;
    else local[0] /= 2;
  }
}

}  // namespace opencl

// ---------------------------------------------------------------------------------------------------------
// Registry entry points (host/src/core/backends.hpp)

std::vector<DeviceInfo> opencl_devices() {
  std::vector<DeviceInfo> out;
  for (auto& entry : opencl::list_devices()) out.push_back(std::move(entry.info));
  return out;
}

std::unique_ptr<Device> open_opencl_device(int index, const DeviceOptions& options) {
  auto list = opencl::list_devices();
  if (index < 0 || index >= int(list.size()))
    throw Error(ErrorKind::backend_unavailable, "OpenCL has no device " + std::to_string(index) + " (" +
                                                    std::to_string(list.size()) + " found)");
  auto& entry = list[std::size_t(index)];
  return std::make_unique<opencl::ClDevice>(entry.platform, entry.device, std::move(entry.info), options);
}

}  // namespace aquavis
