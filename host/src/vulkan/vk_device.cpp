// The Vulkan backend: device, buffers, images, streams (design notes in vk_device.hpp).
#include "vk_device.hpp"

#include <algorithm>
#include <cstring>
#include <utility>

#include "../core/backends.hpp"
#include "aquavis/kernels.hpp"

namespace aquavis::vk {
namespace {

constexpr VkDeviceSize round_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

constexpr VkBufferUsageFlags staging_usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkDeviceSize staging_chunk = VkDeviceSize(4) << 20;   // first chunk of a stream's staging arena
constexpr std::uint32_t queries_per_batch = 512;                // 256 timed steps per submission
constexpr std::uint32_t sets_per_pool = 16;

// Memory properties aquavis never allocates from (they need features or extensions it does not enable).
constexpr VkMemoryPropertyFlags unusable_memory = VK_MEMORY_PROPERTY_PROTECTED_BIT | VK_MEMORY_PROPERTY_LAZILY_ALLOCATED_BIT |
                                                  VkMemoryPropertyFlags(0x40) /* DEVICE_COHERENT_AMD */ |
                                                  VkMemoryPropertyFlags(0x80) /* DEVICE_UNCACHED_AMD */;

}  // namespace

void bind_whole_buffers(VkDevice device, VkDescriptorSet set, std::span<const BufferBinding> buffers) {
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    infos[i] = {buffers[i].second, 0, VK_WHOLE_SIZE};
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = buffers[i].first;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = descriptor_type(buffers[i].first);
    writes[i].pBufferInfo = &infos[i];
  }
  vkUpdateDescriptorSets(device, std::uint32_t(writes.size()), writes.data(), 0, nullptr);
}

// ---------------------------------------------------------------------------------------------- Buffer

Buffer::Buffer(VulkanDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use) {
  size = round_up(std::max<VkDeviceSize>(size, 4), 4);
  if (device.details().max_allocation && size > device.details().max_allocation)
    throw Error(ErrorKind::invalid_argument, "a buffer of " + std::to_string(size) + " bytes exceeds the device's maxMemoryAllocationSize (" +
                                                 std::to_string(device.details().max_allocation) + ")");
  device_ = device.handle();
  size_ = size;
  try {
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    AQV_VK_CHECK(vkCreateBuffer(device_, &info, nullptr, &buffer_));
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(device_, buffer_, &req);
    const std::uint32_t type = device.memory_type(req.memoryTypeBits, use);
    VkMemoryAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = type;
    AQV_VK_CHECK_AT(fault_injection::Point::alloc, VK_ERROR_OUT_OF_DEVICE_MEMORY, vkAllocateMemory(device_, &alloc, nullptr, &memory_));
    AQV_VK_CHECK(vkBindBufferMemory(device_, buffer_, memory_, 0));
    const VkMemoryPropertyFlags flags = device.details().memory.memoryTypes[type].propertyFlags;
    if (use == MemoryUse::staging && (flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)) {
      void* p = nullptr;
      AQV_VK_CHECK(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &p));
      mapped_ = static_cast<std::uint8_t*>(p);
    }
  } catch (...) {
    release();
    throw;
  }
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    buffer_ = std::exchange(other.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(other.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void Buffer::release() noexcept {
  if (device_ == VK_NULL_HANDLE) return;
  if (buffer_ != VK_NULL_HANDLE) vkDestroyBuffer(device_, buffer_, nullptr);
  if (memory_ != VK_NULL_HANDLE) vkFreeMemory(device_, memory_, nullptr);  // unmaps implicitly
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  size_ = 0;
  device_ = VK_NULL_HANDLE;
}

VulkanImage::~VulkanImage() { owner->wait_idle(); }

VulkanImage::VulkanImage(VulkanDevice& device, const ImageDesc& desc)
    : DeviceImage(desc),
      owner(&device),
      buffer(device, desc.bytes(),
             VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
             MemoryUse::device) {}

// ---------------------------------------------------------------------------------------------- Stream

struct VulkanStream::Batch {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  VkQueryPool queries = VK_NULL_HANDLE;
  std::uint32_t queries_used = 0;
  std::vector<std::string> step_names;  // one per pair of timestamps
  struct Chunk {
    Buffer buffer;
    VkDeviceSize used = 0;
  };
  std::vector<Chunk> staging;
  VkDeviceSize staging_reserve = staging_chunk;
  std::vector<VkDescriptorPool> pools;
  std::size_t pool_index = 0;
  std::vector<std::function<void()>> completions;
  bool host_reads = false;
};

VulkanStream::VulkanStream(VulkanDevice& device) : device_(device) {
  VkCommandPoolCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  info.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  info.queueFamilyIndex = device.details().queue_family;
  AQV_VK_CHECK(vkCreateCommandPool(device.handle(), &info, nullptr, &pool_));
}

VulkanStream::~VulkanStream() {
  // Never throw; never free what the device may still use. A batch whose fence does not signal within
  // a minute is leaked rather than destroyed under the device's feet.
  const VkDevice dev = device_.handle();
  bool leak = false;
  for (auto& b : in_flight_) {
    const VkResult r = vkWaitForFences(dev, 1, &b->fence, VK_TRUE, 60'000'000'000ull);
    if (r != VK_SUCCESS) {
      device_.log_problem(std::string("stream destroyed while its work did not finish: vkWaitForFences returned ") + result_name(r) +
                  "; leaking its resources");
      leak = true;
      break;
    }
  }
  if (leak) {
    for (auto& b : in_flight_) (void)b.release();
  } else {
    for (auto& b : in_flight_) destroy_batch(*b);
  }
  if (open_) destroy_batch(*open_);
  for (auto& b : spare_) destroy_batch(*b);
  if (!leak) vkDestroyCommandPool(dev, pool_, nullptr);
}

void VulkanStream::destroy_batch(Batch& b) noexcept {
  const VkDevice dev = device_.handle();
  if (b.cmd != VK_NULL_HANDLE) vkFreeCommandBuffers(dev, pool_, 1, &b.cmd);
  if (b.fence != VK_NULL_HANDLE) vkDestroyFence(dev, b.fence, nullptr);
  if (b.queries != VK_NULL_HANDLE) vkDestroyQueryPool(dev, b.queries, nullptr);
  for (VkDescriptorPool p : b.pools) vkDestroyDescriptorPool(dev, p, nullptr);
  b.pools.clear();
  b.staging.clear();
  b.cmd = VK_NULL_HANDLE;
  b.fence = VK_NULL_HANDLE;
  b.queries = VK_NULL_HANDLE;
}

VulkanStream::Batch& VulkanStream::recording() {
  if (open_) return *open_;
  std::unique_ptr<Batch> b;
  if (!spare_.empty()) {
    b = std::move(spare_.back());
    spare_.pop_back();
  } else {
    b = std::make_unique<Batch>();
    const VkDevice dev = device_.handle();
    try {
      VkCommandBufferAllocateInfo alloc{};
      alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
      alloc.commandPool = pool_;
      alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      alloc.commandBufferCount = 1;
      AQV_VK_CHECK(vkAllocateCommandBuffers(dev, &alloc, &b->cmd));
      VkFenceCreateInfo fence{};
      fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
      AQV_VK_CHECK(vkCreateFence(dev, &fence, nullptr, &b->fence));
      if (device_.timestamps()) {
        VkQueryPoolCreateInfo q{};
        q.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
        q.queryType = VK_QUERY_TYPE_TIMESTAMP;
        q.queryCount = queries_per_batch;
        AQV_VK_CHECK(vkCreateQueryPool(dev, &q, nullptr, &b->queries));
      }
    } catch (...) {
      destroy_batch(*b);
      throw;
    }
  }
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  try {
    AQV_VK_CHECK(vkBeginCommandBuffer(b->cmd, &begin));
  } catch (...) {
    spare_.push_back(std::move(b));
    throw;
  }
  if (b->queries != VK_NULL_HANDLE) vkCmdResetQueryPool(b->cmd, b->queries, 0, queries_per_batch);
  open_ = std::move(b);
  return *open_;
}

void VulkanStream::begin_step(VkPipelineStageFlags stage, VkAccessFlags access, bool timed) {
  Batch& b = recording();
  // Everything written before (in this or an earlier submission, by a copy or a kernel) is complete and
  // visible before this step reads or writes; this also orders write-after-read.
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = access;
  vkCmdPipelineBarrier(b.cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, stage, 0, 1, &barrier,
                       0, nullptr, 0, nullptr);
  if (timed && b.queries != VK_NULL_HANDLE && b.queries_used + 2 <= queries_per_batch)
    vkCmdWriteTimestamp(b.cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, b.queries, b.queries_used);
}

void VulkanStream::end_step(const char* name) {
  Batch& b = *open_;
  if (b.queries != VK_NULL_HANDLE && b.queries_used + 2 <= queries_per_batch) {
    vkCmdWriteTimestamp(b.cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, b.queries, b.queries_used + 1);
    b.queries_used += 2;
    b.step_names.emplace_back(name);
  }
}

VulkanStream::StagingSlice VulkanStream::stage(VkDeviceSize size) {
  Batch& b = recording();
  size = round_up(std::max<VkDeviceSize>(size, 4), 16);
  if (b.staging.empty() || b.staging.back().used + size > b.staging.back().buffer.size()) {
    VkDeviceSize chunk = std::max(size, b.staging.empty() ? b.staging_reserve : b.staging.back().buffer.size() * 2);
    b.staging.push_back({Buffer(device_, chunk, staging_usage, MemoryUse::staging), 0});
  }
  auto& c = b.staging.back();
  StagingSlice s{c.buffer.handle(), c.used, c.buffer.mapped() + c.used};
  c.used += size;
  return s;
}

VkDescriptorSet VulkanStream::descriptor_set() {
  Batch& b = recording();
  const VkDevice dev = device_.handle();
  VkDescriptorSetLayout layout = device_.set_layout();
  for (;;) {
    if (b.pool_index == b.pools.size()) {
      std::array<VkDescriptorPoolSize, 3> sizes{{{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 0},
                                                 {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 0},
                                                 {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 0}}};
      for (std::uint32_t i = 0; i < layout_bindings; ++i)
        for (auto& size : sizes)
          if (size.type == descriptor_type(i)) size.descriptorCount += sets_per_pool;
      VkDescriptorPoolCreateInfo info{};
      info.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
      info.maxSets = sets_per_pool;
      info.poolSizeCount = std::uint32_t(sizes.size());
      info.pPoolSizes = sizes.data();
      VkDescriptorPool pool = VK_NULL_HANDLE;
      AQV_VK_CHECK(vkCreateDescriptorPool(dev, &info, nullptr, &pool));
      b.pools.push_back(pool);
    }
    VkDescriptorSetAllocateInfo alloc{};
    alloc.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    alloc.descriptorPool = b.pools[b.pool_index];
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    const VkResult r = vkAllocateDescriptorSets(dev, &alloc, &set);
    if (r == VK_SUCCESS) return set;
    if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL)
      throw_failure(r, "vkAllocateDescriptorSets", __FILE__, __LINE__);
    ++b.pool_index;  // this pool is full: the next one (created above when needed)
  }
}

void VulkanStream::copy(const char* name, VkBuffer src, VkDeviceSize src_offset, VkBuffer dst, VkDeviceSize dst_offset,
                        VkDeviceSize size) {
  begin_step(VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, true);
  VkBufferCopy region{src_offset, dst_offset, size};
  vkCmdCopyBuffer(open_->cmd, src, dst, 1, &region);
  end_step(name);
}

void VulkanStream::fill(VkBuffer buffer, VkDeviceSize size, std::uint32_t value) {
  begin_step(VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, false);
  vkCmdFillBuffer(open_->cmd, buffer, 0, size, value);
}

void VulkanStream::dispatch_bytes(const char* name, VkPipeline pipeline, VkDescriptorSet set, const void* push,
                                  std::uint32_t bytes, Grid grid) {
  begin_step(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
             VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT, true);
  const VkCommandBuffer cmd = open_->cmd;
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, device_.pipeline_layout(), 0, 1, &set, 0, nullptr);
  vkCmdPushConstants(cmd, device_.pipeline_layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, bytes, push);
  vkCmdDispatch(cmd, grid.x, grid.y, grid.z);
  end_step(name);
}

void VulkanStream::on_complete(std::function<void()> done, bool host_reads) {
  Batch& b = recording();
  b.completions.push_back(std::move(done));
  b.host_reads = b.host_reads || host_reads;
}

void VulkanStream::submit() {
  if (!open_) return;  // nothing recorded
  Batch& b = *open_;
  if (b.host_reads) {
    VkMemoryBarrier barrier{};
    barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(b.cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
  }
  std::unique_ptr<Batch> batch = std::move(open_);
  try {
    AQV_VK_CHECK(vkEndCommandBuffer(batch->cmd));
    device_.queue_submit(batch->cmd, batch->fence);
  } catch (...) {
    // The recording is lost; its resources go back to the spare list (reset on reuse).
    try {
      recycle(std::move(batch));
    } catch (...) {
    }
    throw;
  }
  in_flight_.push_back(std::move(batch));
}

void VulkanStream::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!in_flight_.empty()) {
    Batch& b = *in_flight_.front();
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
    const std::uint64_t ns = left.count() > 0 ? std::uint64_t(left.count()) : 0;
    const fault_injection::Effect injected = fault_injection::check(fault_injection::Point::wait);
    const VkResult r = injected == fault_injection::Effect::timeout ? VK_TIMEOUT
                       : injected == fault_injection::Effect::fail  ? VK_ERROR_DEVICE_LOST
                                                                    : vkWaitForFences(device_.handle(), 1, &b.fence, VK_TRUE, ns);
    if (r == VK_TIMEOUT) {
      const std::string call = "vkWaitForFences (Stream::wait, timeout " + std::to_string(timeout.count()) + " ms)";
      throw Error(ErrorKind::timeout, api_failure(call.c_str(), "VK_TIMEOUT", "vk_device.cpp", __LINE__));
    }
    if (r != VK_SUCCESS) throw_failure(r, "vkWaitForFences", __FILE__, __LINE__);
    std::unique_ptr<Batch> done = std::move(in_flight_.front());
    in_flight_.erase(in_flight_.begin());
    try {
      finish_batch(*done);
    } catch (...) {
      recycle(std::move(done));
      throw;
    }
    recycle(std::move(done));
  }
}

void VulkanStream::finish_batch(Batch& b) {
  for (auto& f : b.completions) f();
  b.completions.clear();
  timings_.clear();
  if (b.queries != VK_NULL_HANDLE && b.queries_used > 0) {
    std::vector<std::uint64_t> ticks(b.queries_used);
    AQV_VK_CHECK(vkGetQueryPoolResults(device_.handle(), b.queries, 0, b.queries_used, ticks.size() * sizeof(std::uint64_t),
                                       ticks.data(), sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const std::uint32_t bits = device_.details().timestamp_valid_bits;
    const std::uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    const double period = double(device_.limits().timestampPeriod);
    for (std::size_t i = 0; i < b.step_names.size(); ++i) {
      const std::uint64_t t0 = ticks[2 * i] & mask, t1 = ticks[2 * i + 1] & mask;
      const std::uint64_t d = (t1 - t0) & mask;  // wraps at the valid bits
      timings_.push_back({b.step_names[i], double(d) * period * 1e-6});
    }
  }
}

void VulkanStream::recycle(std::unique_ptr<Batch> b) {
  const VkDevice dev = device_.handle();
  b->completions.clear();
  b->step_names.clear();
  b->queries_used = 0;
  b->host_reads = false;
  // Keep one staging chunk of the size this batch needed, so that steady work allocates nothing.
  VkDeviceSize total = 0;
  for (auto& c : b->staging) total += c.buffer.size();
  if (b->staging.size() > 1) {
    b->staging.clear();
    b->staging_reserve = round_up(total, staging_chunk);
  } else {
    for (auto& c : b->staging) c.used = 0;
  }
  for (VkDescriptorPool p : b->pools) vkResetDescriptorPool(dev, p, 0);
  b->pool_index = 0;
  std::unique_ptr<Batch> keep = std::move(b);
  spare_.push_back(std::move(keep));
  Batch& s = *spare_.back();
  AQV_VK_CHECK(vkResetFences(dev, 1, &s.fence));
  AQV_VK_CHECK(vkResetCommandBuffer(s.cmd, 0));
}

// ---------------------------------------------------------------------------------------------- Device

VulkanDevice::VulkanDevice(std::shared_ptr<Instance> instance, VkPhysicalDevice physical, int index,
                           const std::string& cache_dir)
    : instance_(std::move(instance)), physical_(physical) {
  details_ = query_details(physical);
  info_ = describe(physical, index);
  try {
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue{};
    queue.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
    queue.queueFamilyIndex = details_.queue_family;
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;
    std::vector<const char*> extensions;
    if (details_.portability_subset) extensions.push_back("VK_KHR_portability_subset");
    VkDeviceCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    info.enabledExtensionCount = std::uint32_t(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    AQV_VK_CHECK(vkCreateDevice(physical_, &info, nullptr, &device_));
    vkGetDeviceQueue(device_, details_.queue_family, 0, &queue_);

    // The union of the families' bindings (vk_abi.hpp).
    std::array<VkDescriptorSetLayoutBinding, layout_bindings> bindings{};
    for (std::uint32_t i = 0; i < layout_bindings; ++i) {
      bindings[i].binding = i;
      bindings[i].descriptorType = descriptor_type(i);
      bindings[i].descriptorCount = 1;
      bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    }
    VkDescriptorSetLayoutCreateInfo set{};
    set.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    set.bindingCount = layout_bindings;
    set.pBindings = bindings.data();
    AQV_VK_CHECK(vkCreateDescriptorSetLayout(device_, &set, nullptr, &set_layout_));
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, layout_push_bytes};
    VkPipelineLayoutCreateInfo layout{};
    layout.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    layout.setLayoutCount = 1;
    layout.pSetLayouts = &set_layout_;
    layout.pushConstantRangeCount = 1;
    layout.pPushConstantRanges = &range;
    AQV_VK_CHECK(vkCreatePipelineLayout(device_, &layout, nullptr, &pipeline_layout_));

    pipeline_cache_path_ = pipeline_cache_file(cache_dir, details_.properties);
    const std::vector<std::uint8_t> initial = load_pipeline_cache(pipeline_cache_path_, details_.properties, *instance_);
    VkPipelineCacheCreateInfo cache{};
    cache.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO;
    cache.initialDataSize = initial.size();
    cache.pInitialData = initial.empty() ? nullptr : initial.data();
    if (vkCreatePipelineCache(device_, &cache, nullptr, &pipeline_cache_) != VK_SUCCESS) {
      log_problem("the saved pipeline cache was refused; starting with an empty one");
      cache.initialDataSize = 0;
      cache.pInitialData = nullptr;
      AQV_VK_CHECK(vkCreatePipelineCache(device_, &cache, nullptr, &pipeline_cache_));
    }

    VkCommandPoolCreateInfo pool{};
    pool.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pool.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pool.queueFamilyIndex = details_.queue_family;
    AQV_VK_CHECK(vkCreateCommandPool(device_, &pool, nullptr, &once_pool_));
    VkFenceCreateInfo fence{};
    fence.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    AQV_VK_CHECK(vkCreateFence(device_, &fence, nullptr, &once_fence_));

    const auto& l = limits();
    local_size_ = std::min({64u, l.maxComputeWorkGroupSize[0], l.maxComputeWorkGroupInvocations});
  } catch (...) {
    destroy();
    throw;
  }
}

VulkanDevice::~VulkanDevice() { destroy(); }

void VulkanDevice::destroy() noexcept {
  if (device_ == VK_NULL_HANDLE) return;
  const VkResult idle = vkDeviceWaitIdle(device_);
  if (idle != VK_SUCCESS) log_problem(std::string("vkDeviceWaitIdle at device close returned ") + result_name(idle));
  if (pipeline_cache_ != VK_NULL_HANDLE) {
    try {
      std::size_t size = 0;
      if (vkGetPipelineCacheData(device_, pipeline_cache_, &size, nullptr) == VK_SUCCESS && size > 0) {
        std::vector<std::uint8_t> data(size);
        if (vkGetPipelineCacheData(device_, pipeline_cache_, &size, data.data()) == VK_SUCCESS) {
          data.resize(size);
          save_pipeline_cache(pipeline_cache_path_, data, *instance_);
        }
      }
    } catch (const std::exception& e) {
      log_problem(std::string("cannot save the pipeline cache: ") + e.what());
    }
  }
  for (auto& [key, p] : pipelines_) vkDestroyPipeline(device_, p, nullptr);
  pipelines_.clear();
  if (pipeline_cache_ != VK_NULL_HANDLE) vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
  if (pipeline_layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(device_, pipeline_layout_, nullptr);
  if (set_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
  if (once_fence_ != VK_NULL_HANDLE) vkDestroyFence(device_, once_fence_, nullptr);
  if (once_pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(device_, once_pool_, nullptr);
  vkDestroyDevice(device_, nullptr);
  device_ = VK_NULL_HANDLE;
}

std::uint32_t VulkanDevice::memory_type(std::uint32_t allowed, MemoryUse use) const {
  const VkPhysicalDeviceMemoryProperties& m = details_.memory;
  VkMemoryPropertyFlags required = 0, preferred = 0;
  if (use == MemoryUse::device) {
    preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  } else {
    required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
  }
  for (VkMemoryPropertyFlags want : {required | preferred, required})
    for (std::uint32_t i = 0; i < m.memoryTypeCount; ++i) {
      const VkMemoryPropertyFlags f = m.memoryTypes[i].propertyFlags;
      if ((allowed & (1u << i)) && (f & want) == want && !(f & unusable_memory)) return i;
    }
  throw Error(ErrorKind::device, std::string("the device has no memory type for ") +
                                     (use == MemoryUse::device ? "device buffers" : "host-visible coherent staging buffers"));
}

VkPipeline VulkanDevice::pipeline(const std::string& kernel, std::span<const std::uint32_t> constants) {
  std::string key = kernel;
  for (std::uint32_t v : constants) {
    key.push_back('/');
    key.append(std::to_string(v));
  }
  std::lock_guard lock(pipeline_mutex_);
  if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
  const std::span<const std::uint32_t> code = kernels::spirv(kernel);
  if (code.empty()) throw Error(ErrorKind::device, "the Vulkan kernel '" + kernel + "' is not embedded in this build");
  VkShaderModuleCreateInfo module_info{};
  module_info.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  module_info.codeSize = code.size() * sizeof(std::uint32_t);
  module_info.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  AQV_VK_CHECK(vkCreateShaderModule(device_, &module_info, nullptr, &module));
  std::vector<VkSpecializationMapEntry> entries(constants.size());
  for (std::uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, i * 4u, 4u};
  VkSpecializationInfo spec{};
  spec.mapEntryCount = std::uint32_t(entries.size());
  spec.pMapEntries = entries.data();
  spec.dataSize = constants.size_bytes();
  spec.pData = constants.data();
  VkComputePipelineCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &spec;
  info.layout = pipeline_layout_;
  VkPipeline p = VK_NULL_HANDLE;
  const VkResult r = fault_injection::fails(fault_injection::Point::build)
                         ? VK_ERROR_OUT_OF_DEVICE_MEMORY
                         : vkCreateComputePipelines(device_, pipeline_cache_, 1, &info, nullptr, &p);
  vkDestroyShaderModule(device_, module, nullptr);
  if (r != VK_SUCCESS) throw_failure(r, ("vkCreateComputePipelines(" + kernel + ")").c_str(), __FILE__, __LINE__);
  pipelines_.emplace(key, p);
  return p;
}

Grid VulkanDevice::grid(std::uint64_t items, std::uint32_t local, std::uint32_t z) const {
  const auto& l = limits();
  const std::uint64_t groups = std::max<std::uint64_t>(1, (items + local - 1) / local);
  Grid g;
  g.x = std::uint32_t(std::min<std::uint64_t>(groups, l.maxComputeWorkGroupCount[0]));
  const std::uint64_t y = (groups + g.x - 1) / g.x;
  if (y > l.maxComputeWorkGroupCount[1] || z > l.maxComputeWorkGroupCount[2])
    throw Error(ErrorKind::invalid_argument, "a dispatch of " + std::to_string(items) + " x " + std::to_string(z) +
                                                 " work items exceeds the device's maxComputeWorkGroupCount");
  g.y = std::uint32_t(y);
  g.z = z;
  return g;
}

void VulkanDevice::wait_idle() noexcept {
  std::lock_guard lock(queue_mutex_);
  const VkResult r = vkQueueWaitIdle(queue_);
  if (r != VK_SUCCESS) log_problem(std::string("vkQueueWaitIdle returned ") + result_name(r));
}

void VulkanDevice::queue_submit(VkCommandBuffer cmd, VkFence fence) {
  VkSubmitInfo submit{};
  submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  std::lock_guard lock(queue_mutex_);
  AQV_VK_CHECK_AT(fault_injection::Point::submit, VK_ERROR_DEVICE_LOST, vkQueueSubmit(queue_, 1, &submit, fence));
}

void VulkanDevice::run_now(const std::function<void(VkCommandBuffer)>& record) {
  std::lock_guard lock(once_mutex_);
  VkCommandBufferAllocateInfo alloc{};
  alloc.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  alloc.commandPool = once_pool_;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  AQV_VK_CHECK(vkAllocateCommandBuffers(device_, &alloc, &cmd));
  struct Free {
    VkDevice d;
    VkCommandPool p;
    VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } free_cmd{device_, once_pool_, cmd};
  VkCommandBufferBeginInfo begin{};
  begin.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  AQV_VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  record(cmd);
  // Make the writes visible to every later command on the queue.
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                          VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0,
                       nullptr);
  AQV_VK_CHECK(vkEndCommandBuffer(cmd));
  AQV_VK_CHECK(vkResetFences(device_, 1, &once_fence_));
  queue_submit(cmd, once_fence_);
  AQV_VK_CHECK(vkWaitForFences(device_, 1, &once_fence_, VK_TRUE, 60'000'000'000ull));
}

VulkanStream& VulkanDevice::stream_of(Stream& stream) {
  auto* s = dynamic_cast<VulkanStream*>(&stream);
  if (!s) throw Error(ErrorKind::invalid_argument, "the stream belongs to another backend than Vulkan");
  if (&s->device() != this) throw Error(ErrorKind::invalid_argument, "the stream belongs to another Vulkan device");
  return *s;
}

VulkanImage& VulkanDevice::image_of(const DeviceImage& image, const char* what) {
  auto* p = dynamic_cast<const VulkanImage*>(&image);
  if (!p) throw Error(ErrorKind::invalid_argument, std::string(what) + " belongs to another backend than Vulkan");
  if (p->owner != this) throw Error(ErrorKind::invalid_argument, std::string(what) + " belongs to another Vulkan device");
  return const_cast<VulkanImage&>(*p);
}

std::unique_ptr<Stream> VulkanDevice::create_stream() { return std::make_unique<VulkanStream>(*this); }

const OpTable& VulkanDevice::op_table() const { return vk::op_table(); }

std::unique_ptr<DeviceImage> VulkanDevice::new_image(const ImageDesc& desc) {
  return std::make_unique<VulkanImage>(*this, desc);
}

void VulkanDevice::record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) {
  VulkanStream& s = stream_of(stream);
  VulkanImage& image = image_of(dst, "upload target");
  const std::size_t row = src.desc.row_bytes(), bytes = src.desc.bytes();
  const VkDeviceSize padded = round_up(bytes, 4);
  const VulkanStream::StagingSlice slice = s.stage(padded);
  if (src.stride_bytes == row) {
    std::memcpy(slice.data, src.data, bytes);
  } else {
    for (int y = 0; y < src.desc.height; ++y) std::memcpy(slice.data + std::size_t(y) * row, src.row(y), row);
  }
  std::memset(slice.data + bytes, 0, std::size_t(padded - bytes));
  s.copy("upload", slice.buffer, slice.offset, image.buffer.handle(), 0, padded);
}

void VulkanDevice::record_download(Stream& stream, const DeviceImage& src, ImageView dst) {
  VulkanStream& s = stream_of(stream);
  VulkanImage& image = image_of(src, "download source");
  const std::size_t bytes = dst.desc.bytes();
  const VulkanStream::StagingSlice slice = s.stage(bytes);
  s.copy("download", image.buffer.handle(), 0, slice.buffer, slice.offset, bytes);
  s.on_complete(
      [dst, data = slice.data] {
        const std::size_t row = dst.desc.row_bytes();
        if (dst.stride_bytes == row) {
          std::memcpy(dst.data, data, dst.desc.bytes());
        } else {
          for (int y = 0; y < dst.desc.height; ++y) std::memcpy(dst.row(y), data + std::size_t(y) * row, row);
        }
      },
      true);
}

}  // namespace aquavis::vk

namespace aquavis {

std::unique_ptr<Device> open_vulkan_device(int index, const DeviceOptions& options) {
  auto instance = vk::Instance::create(options);
  if (index < 0 || std::size_t(index) >= instance->devices().size())
    throw Error(ErrorKind::backend_unavailable, "the vulkan backend has no device " + std::to_string(index) + " (" +
                                                    std::to_string(instance->devices().size()) + " found)");
  VkPhysicalDevice physical = instance->devices()[std::size_t(index)];
  return std::make_unique<vk::VulkanDevice>(std::move(instance), physical, index, options.cache_dir);
}

}  // namespace aquavis
