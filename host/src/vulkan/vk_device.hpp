// The Vulkan device, its buffers, images and streams (internal to the backend).
//
// Design (see also vk_device.cpp and vk_msrcr.cpp):
//  - Every image and every work plane is a VkBuffer with its own VkDeviceMemory, device-local when the
//    device has such memory; image rows are tightly packed, sizes rounded up to 4 bytes (shaders read
//    and write whole words).
//  - Staging: each stream owns, per recorded submission, a small arena of host-visible coherent buffers
//    (host-cached when available). upload() copies the caller's pixels into that arena at once and
//    records a vkCmdCopyBuffer; download() records the reverse copy, and the memcpy into the caller's
//    (possibly padded) view runs in Stream::wait() after the fence. The arena is recycled when its
//    submission has completed and kept as one chunk of the size needed so far, so steady work
//    allocates nothing. Staging is used even when device memory is host-visible (lavapipe, integrated
//    GPUs): it keeps uploads ordered with work already recorded or in flight.
//  - One command buffer per submission (one vkQueueSubmit with a fence). Before every recorded command
//    a global memory barrier makes all earlier compute and transfer writes (of this or an earlier
//    submission) available and visible to the command's reads and writes, which also orders
//    write-after-read; a submission with downloads ends with a transfer/compute -> host barrier.
//  - Timestamps (when the queue family has timestampValidBits > 0) bracket every dispatch and copy;
//    timings() gives the steps of the last completed submission.
//  - Pipelines: one layout for all kernels, the union of the families' ABIs (vk_abi.hpp: one descriptor
//    set of storage buffers, one uniform buffer and uniform texel buffer views; one push-constant
//    range), created lazily per kernel and specialisation constants and kept for the device's
//    lifetime, with a VkPipelineCache loaded from and saved to disk. Each family's bindings, constant
//    ids and push block are in its kernels/common/<family>_abi.h. Descriptor sets come from
//    per-submission pools, reset when it completes.
//  - Destroying an image, a tensor or an op that owns buffers waits for the queue to be idle first (its
//    buffers may be in use).
#pragma once
#include <array>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "vk_abi.hpp"
#include "vk_common.hpp"

namespace aquavis::vk {

class VulkanDevice;

enum class MemoryUse {
  device,   // device-local when possible (any memory type otherwise)
  staging,  // host-visible and coherent, host-cached when possible
};

// A VkBuffer with its own memory, mapped persistently when host-visible. Move-only.
class Buffer {
 public:
  Buffer() = default;
  Buffer(VulkanDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
  ~Buffer() { release(); }
  Buffer(Buffer&& other) noexcept { *this = std::move(other); }
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  std::uint8_t* mapped() const { return mapped_; }  // null unless host-visible
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

 private:
  void release() noexcept;
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  std::uint8_t* mapped_ = nullptr;
};


// Points storage-buffer bindings of `set` at whole buffers: {binding, buffer} pairs.
using BufferBinding = std::pair<std::uint32_t, VkBuffer>;
void bind_whole_buffers(VkDevice device, VkDescriptorSet set, std::span<const BufferBinding> buffers);

// A dispatch grid: (x, y) spread the groups of one z slice past maxComputeWorkGroupCount[0].
struct Grid {
  std::uint32_t x = 1, y = 1, z = 1;
};

class VulkanStream;

class VulkanImage final : public DeviceImage {
 public:
  VulkanImage(VulkanDevice& device, const ImageDesc& desc);
  ~VulkanImage() override;  // waits until submitted work is done: the buffer may still be in use
  VulkanDevice* owner;
  Buffer buffer;
};

// A float tensor (vk_siam.cpp): shape().elements() floats in one device-local storage buffer, [n][c][y][x].
class VulkanTensor final : public DeviceTensor {
 public:
  VulkanTensor(VulkanDevice& device, const reference::TensorShape& shape);
  ~VulkanTensor() override;  // waits until submitted work is done: the buffer may still be in use
  VulkanDevice* owner;
  Buffer buffer;
};

class VulkanDevice final : public Device {
 public:
  // `cache_dir`: the pipeline cache's folder, "" for none.
  VulkanDevice(std::shared_ptr<Instance> instance, VkPhysicalDevice physical, int index, const std::string& cache_dir);
  ~VulkanDevice() override;
  VulkanDevice(const VulkanDevice&) = delete;
  VulkanDevice& operator=(const VulkanDevice&) = delete;

  const DeviceInfo& info() const override { return info_; }
  std::unique_ptr<Stream> create_stream() override;
  const OpTable& op_table() const override;

  // For the rest of the backend.
  VkDevice handle() const { return device_; }
  const PhysicalDeviceDetails& details() const { return details_; }
  const VkPhysicalDeviceLimits& limits() const { return details_.properties.limits; }
  bool timestamps() const { return details_.timestamp_valid_bits > 0; }
  std::uint32_t memory_type(std::uint32_t allowed_bits, MemoryUse use) const;
  VkPipelineLayout pipeline_layout() const { return pipeline_layout_; }
  VkDescriptorSetLayout set_layout() const { return set_layout_; }
  // The pipeline of kernels/vulkan/<kernel>.comp with these specialisation constants (value i for
  // constant_id i, as the kernel's family ABI header numbers them); created on first use.
  VkPipeline pipeline(const std::string& kernel, std::span<const std::uint32_t> constants);
  // A workgroup size for 1-D kernels (64, or the device's maximum when smaller).
  std::uint32_t local_size() const { return local_size_; }
  // The grid for `items` invocations of `local` each per z slice; throws if the device cannot launch it.
  Grid grid(std::uint64_t items, std::uint32_t local, std::uint32_t z = 1) const;
  void queue_submit(VkCommandBuffer cmd, VkFence fence);
  // Waits until everything submitted to the queue has completed (before freeing what it may use);
  // problems are logged, never thrown.
  void wait_idle() noexcept;
  void log_problem(const std::string& message) const noexcept { instance_->log_problem(message); }
  // Records with `record`, submits and waits; for one-off work such as uploading MSRCR tables.
  void run_now(const std::function<void(VkCommandBuffer)>& record);
  VulkanStream& stream_of(Stream& stream);
  VulkanImage& image_of(const DeviceImage& image, const char* what);
  VulkanTensor& tensor_of(const DeviceTensor& tensor, const char* what);

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override;
  void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) override;
  void record_download(Stream& stream, const DeviceImage& src, ImageView dst) override;
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override;  // vk_siam.cpp
  void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) override;
  void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) override;

 private:
  std::shared_ptr<Instance> instance_;
  VkPhysicalDevice physical_;
  PhysicalDeviceDetails details_;
  DeviceInfo info_;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::mutex queue_mutex_;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
  std::string pipeline_cache_path_;
  std::mutex pipeline_mutex_;
  std::map<std::string, VkPipeline> pipelines_;
  std::mutex once_mutex_;
  VkCommandPool once_pool_ = VK_NULL_HANDLE;
  VkFence once_fence_ = VK_NULL_HANDLE;
  std::uint32_t local_size_ = 64;
  void destroy() noexcept;
};

class VulkanStream final : public Stream {
 public:
  explicit VulkanStream(VulkanDevice& device);
  ~VulkanStream() override;
  VulkanStream(const VulkanStream&) = delete;
  VulkanStream& operator=(const VulkanStream&) = delete;

  void submit() override;
  void wait(std::chrono::milliseconds timeout) override;
  std::vector<DispatchTiming> timings() const override { return timings_; }

  VulkanDevice& device() const { return device_; }

  // Recording helpers: each starts a recording when none is open.
  struct StagingSlice {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    std::uint8_t* data = nullptr;
  };
  // Host-visible memory that lives until the current recording has completed.
  StagingSlice stage(VkDeviceSize size);
  // A descriptor set of the shared layout, valid until the current recording has completed.
  VkDescriptorSet descriptor_set();
  void copy(const char* name, VkBuffer src, VkDeviceSize src_offset, VkBuffer dst, VkDeviceSize dst_offset,
            VkDeviceSize size);
  void fill(VkBuffer buffer, VkDeviceSize size, std::uint32_t value);  // untimed
  // `push` is the kernel family's push-constant block (AQV_VK_PUSH_STRUCT), pushed at offset 0.
  template <class Push>
  void dispatch(const char* name, VkPipeline pipeline, VkDescriptorSet set, const Push& push, Grid grid) {
    static_assert(std::is_trivially_copyable_v<Push> && sizeof(Push) % 4 == 0 && sizeof(Push) <= layout_push_bytes);
    dispatch_bytes(name, pipeline, set, &push, std::uint32_t(sizeof push), grid);
  }
  // Runs in wait() once the current recording has completed (host copies of downloads).
  void on_complete(std::function<void()> done, bool host_reads);

 private:
  struct Batch;
  Batch& recording();
  void dispatch_bytes(const char* name, VkPipeline pipeline, VkDescriptorSet set, const void* push, std::uint32_t bytes,
                      Grid grid);
  // A barrier before the next command and, when timed, its start timestamp (end_step writes the end).
  void begin_step(VkPipelineStageFlags stage, VkAccessFlags access, bool timed);
  void end_step(const char* name);
  void finish_batch(Batch& batch);
  void recycle(std::unique_ptr<Batch> batch);
  void destroy_batch(Batch& batch) noexcept;

  VulkanDevice& device_;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::unique_ptr<Batch> open_;                   // being recorded
  std::vector<std::unique_ptr<Batch>> in_flight_;  // submitted, in submission order
  std::vector<std::unique_ptr<Batch>> spare_;      // completed, ready for reuse
  std::vector<DispatchTiming> timings_;
};

// The op makers, one per family (vk_ops.cpp; each defined in its family's vk_<family>.cpp).
const OpTable& op_table();

// The on-disk pipeline cache (vk_pipeline_cache.cpp): the file for this device, or "" when no cache
// folder can be found; load returns empty data when there is no usable file. Never throw.
std::string pipeline_cache_file(const std::string& cache_dir, const VkPhysicalDeviceProperties& properties);
std::vector<std::uint8_t> load_pipeline_cache(const std::string& path, const VkPhysicalDeviceProperties& properties,
                                              const Instance& instance);
void save_pipeline_cache(const std::string& path, const std::vector<std::uint8_t>& data, const Instance& instance);

}  // namespace aquavis::vk
