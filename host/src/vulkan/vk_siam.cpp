// Device tensors of the Vulkan backend. A tensor
// is one device-local storage buffer of shape().elements() floats; uploads and downloads go through the
// stream's staging arena like images (vk_device.cpp): upload_tensor copies the caller's floats at once
// and records the copy, download_tensor records the copy and fills the caller's floats in Stream::wait().
// The kernels are in vk_xcorr.cpp and vk_siam_features.cpp.
#include <cstring>
#include <string>

#include "vk_device.hpp"

namespace aquavis::vk {

namespace {

constexpr VkBufferUsageFlags tensor_usage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

VkDeviceSize tensor_bytes(const reference::TensorShape& shape) { return 4 * VkDeviceSize(shape.elements()); }

}  // namespace

VulkanTensor::VulkanTensor(VulkanDevice& device, const reference::TensorShape& shape)
    : DeviceTensor(shape), owner(&device), buffer(device, tensor_bytes(shape), tensor_usage, MemoryUse::device) {}

VulkanTensor::~VulkanTensor() { owner->wait_idle(); }

VulkanTensor& VulkanDevice::tensor_of(const DeviceTensor& tensor, const char* what) {
  auto* p = dynamic_cast<const VulkanTensor*>(&tensor);
  if (!p) throw Error(ErrorKind::invalid_argument, std::string(what) + " belongs to another backend than Vulkan");
  if (p->owner != this) throw Error(ErrorKind::invalid_argument, std::string(what) + " belongs to another Vulkan device");
  return const_cast<VulkanTensor&>(*p);
}

std::unique_ptr<DeviceTensor> VulkanDevice::new_tensor(const reference::TensorShape& shape) {
  // The kernels index floats with 32-bit uints and bind whole buffers.
  const std::uint64_t limit = limits().maxStorageBufferRange;
  if (shape.elements() >= (1ll << 30) || tensor_bytes(shape) > limit)
    throw Error(ErrorKind::invalid_argument, "a " + to_string(shape) + " tensor needs " + std::to_string(tensor_bytes(shape)) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  return std::make_unique<VulkanTensor>(*this, shape);
}

void VulkanDevice::record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) {
  VulkanStream& s = stream_of(stream);
  VulkanTensor& tensor = tensor_of(dst, "upload_tensor target");
  const VkDeviceSize bytes = tensor_bytes(dst.shape());
  const VulkanStream::StagingSlice slice = s.stage(bytes);
  std::memcpy(slice.data, src, std::size_t(bytes));
  s.copy("upload_tensor", slice.buffer, slice.offset, tensor.buffer.handle(), 0, bytes);
}

void VulkanDevice::record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) {
  VulkanStream& s = stream_of(stream);
  VulkanTensor& tensor = tensor_of(src, "download_tensor source");
  const VkDeviceSize bytes = tensor_bytes(src.shape());
  const VulkanStream::StagingSlice slice = s.stage(bytes);
  s.copy("download_tensor", tensor.buffer.handle(), 0, slice.buffer, slice.offset, bytes);
  s.on_complete([dst, data = slice.data, bytes] { std::memcpy(dst, data, std::size_t(bytes)); }, true);
}

}  // namespace aquavis::vk
