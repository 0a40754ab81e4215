// Squeeze-and-excite on OpenCL: kernels/opencl/squeeze_excite.cl, two dispatches per enqueue on the
// stream's in-order queue.
// - "se_gates": one work-group per map computes the channel means (vector sums along the plane), the
//   hidden units and the gates, staged in local memory, into the op's own [count][channels] gate tensor.
//   CPU devices (tuning vec > 1) take one work-item per group (a group runs on one core anyway); GPUs a
//   work-item per channel / hidden unit, up to 256.
// - "se_apply": out = after(in * gate), a work-item per unroll vectors of a plane.
// The gate tensor is the op's: one op serves one stream at a time (the in-order queue orders its two
// kernels). Plans and tensor shapes are checked by the family (host/src/ops/squeeze_excite.cpp).
#include <algorithm>
#include <limits>
#include <string>

#include "aquavis/ops/squeeze_excite.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

// CPU path: work-items per se_apply work-group up to about this many vectors.
constexpr std::size_t kGroupVectors = 2048;

class ClSqueezeExcite final : public SqueezeExcite {
 public:
  ClSqueezeExcite(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
              const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) override;

 private:
  ClDevice& device_;
  std::unique_ptr<DeviceTensor> gates_;
  KernelHandle gates_kernel_, apply_kernel_;
  std::size_t gates_global_ = 1, gates_local_ = 1;
  std::size_t apply_global_[2] = {1, 1}, apply_local_[2] = {1, 1};
  cl_uint blocks_ = 0;  // se_apply blocks per plane
};

ClSqueezeExcite::ClSqueezeExcite(ClDevice& device, const Spec& spec) : SqueezeExcite(spec), device_(device) {
  const reference::SqueezeExcitePlan& p = plan();
  const Tuning& t = device.tuning();
  const reference::TensorShape is = p.input_shape();
  constexpr long long kMax = std::numeric_limits<cl_uint>::max() / 2;
  if (is.elements() > kMax)
    throw Error(ErrorKind::invalid_argument, "squeeze-excite of " + to_string(is) + " on OpenCL: more than " +
                                                 std::to_string(kMax) + " elements");
  const std::size_t plane = std::size_t(p.height) * std::size_t(p.width), planes = std::size_t(p.count * p.channels);
  const int unroll = t.vec > 1 ? t.unroll : 1;
  const std::string options = "-DAQV_VEC=" + std::to_string(t.vec) + " -DAQV_SE_UNROLL=" + std::to_string(unroll) +
                              " -DAQV_SE_GATE=" + std::to_string(int(p.gate)) +
                              " -DAQV_SE_AFTER=" + std::to_string(int(p.after));
  const cl_program program = device.program("squeeze_excite", options);
  gates_kernel_ = device.create_kernel(program, "se_gates");
  apply_kernel_ = device.create_kernel(program, "se_apply");
  gates_ = device.create_tensor({p.count, p.channels, 1, 1});

  const auto local_mem = device_value<cl_ulong>(device.device_id(), CL_DEVICE_LOCAL_MEM_SIZE);
  if (std::size_t(p.channels + p.hidden) * sizeof(float) > local_mem)
    throw Error(ErrorKind::invalid_argument, "squeeze-excite of " + std::to_string(p.channels) + " channels and " +
                                                 std::to_string(p.hidden) + " hidden units does not fit the local memory of '" +
                                                 device.info().name + "'");
  gates_local_ = 1;
  if (t.vec == 1) {
    gates_local_ = std::min<std::size_t>(floor_pow2(std::size_t(std::max(p.channels, p.hidden))), 256);
    gates_local_ = std::min(gates_local_, floor_pow2(device.max_work_group(gates_kernel_.get())));
  }
  gates_global_ = std::size_t(p.count) * gates_local_;

  const std::size_t block = std::size_t(t.vec * unroll);
  blocks_ = cl_uint((plane + block - 1) / block);
  const std::size_t max_local = device.max_work_group(apply_kernel_.get());
  if (t.vec == 1) {
    std::size_t local[2] = {t.pixel_local[0], t.pixel_local[1]};
    while (local[0] > 1 && local[0] / 2 >= blocks_) local[0] /= 2;
    fit_work_group(local, max_local);
    apply_local_[0] = local[0];
    apply_local_[1] = local[1];
  } else {
    const std::size_t items = std::size_t(blocks_) * planes;
    const std::size_t min_groups = 2 * std::max<std::size_t>(1, device.info().compute_units);
    std::size_t group = std::max<std::size_t>(1, kGroupVectors / std::size_t(unroll));
    group = std::min({group, std::max<std::size_t>(1, items / min_groups), max_local});
    apply_local_[0] = std::min<std::size_t>(blocks_, group);
    apply_local_[1] = std::max<std::size_t>(1, std::min(planes, group / apply_local_[0]));
  }
  apply_global_[0] = round_up(blocks_, apply_local_[0]);
  apply_global_[1] = round_up(planes, apply_local_[1]);
}

void ClSqueezeExcite::record(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
                             const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) {
  const reference::SqueezeExcitePlan& p = plan();
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.tensor_of(input, "squeeze-excite input").mem();
  const cl_mem w1 = device_.tensor_of(fc1, "squeeze-excite fc1").mem();
  const cl_mem b1 = device_.tensor_of(fc1_bias, "squeeze-excite fc1 bias").mem();
  const cl_mem w2 = device_.tensor_of(fc2, "squeeze-excite fc2").mem();
  const cl_mem b2 = device_.tensor_of(fc2_bias, "squeeze-excite fc2 bias").mem();
  const cl_mem o = device_.tensor_of(out, "squeeze-excite output").mem();
  const cl_mem g = device_.tensor_of(*gates_, "squeeze-excite gates").mem();
  const cl_uint channels = cl_uint(p.channels), hidden = cl_uint(p.hidden), plane = cl_uint(p.height) * cl_uint(p.width),
                planes = cl_uint(p.count) * channels;

  const cl_kernel gk = gates_kernel_.get();
  set_args(gk, "se_gates", in, w1, b1, w2, b2, g);
  AQV_CL_CHECK(clSetKernelArg(gk, 6, std::size_t(p.channels) * sizeof(float), nullptr));  // local memory: size only
  AQV_CL_CHECK(clSetKernelArg(gk, 7, std::size_t(p.hidden) * sizeof(float), nullptr));
  const cl_uint rest[] = {channels, hidden, plane};
  for (cl_uint i = 0; i < cl_uint(std::size(rest)); ++i) AQV_CL_CHECK(clSetKernelArg(gk, 8 + i, sizeof(cl_uint), &rest[i]));
  s.dispatch("se_gates", gk, 1, &gates_global_, &gates_local_);

  const cl_kernel ak = apply_kernel_.get();
  set_args(ak, "se_apply", in, g, o, plane, planes, blocks_);
  s.dispatch("se_apply", ak, 2, apply_global_, apply_local_);
}

}  // namespace

std::unique_ptr<SqueezeExcite> make(ClDevice& device, const SqueezeExcite::Spec& spec) {
  return std::make_unique<ClSqueezeExcite>(device, spec);
}

}  // namespace aquavis::opencl
