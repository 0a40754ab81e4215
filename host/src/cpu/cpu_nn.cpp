// The CPU backend's network ops: conv2d and squeeze-excite on tensors in host memory.
#include <algorithm>

#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "cpu_device.hpp"
#include "cpu_siam.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {
namespace {

// One task per output plane: the plane accumulates weight x (strided) input row, tap by tap, so the
// inner loop runs along x over contiguous outputs (GCC vectorises it; at stride 1 over contiguous
// inputs too). Summation order: input channel, kernel row, kernel column -- the reference's, per output,
// except that padding taps are skipped in whole runs; hence equal on integer data, tolerance otherwise.
class CpuConv2d final : public Conv2d {
 public:
  CpuConv2d(CpuDevice& device, const Spec& spec) : Conv2d(spec), arena_(device.arena()) {}

 protected:
  void record(Stream&, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias, DeviceTensor& out,
              const DeviceTensor* residual) override {
    const reference::Conv2dPlan& p = plan();
    const int H = p.in_height, W = p.in_width, oh = p.out_height(), ow = p.out_width(), k = p.kernel, s = p.stride;
    const int per_group_in = p.in_channels / p.groups, per_group_out = p.out_channels / p.groups;
    const float* in = as_cpu(input).values.data();
    const float* w = as_cpu(weights).values.data();
    const float* b = as_cpu(bias).values.data();
    const float* r = residual ? as_cpu(*residual).values.data() : nullptr;
    float* o = as_cpu(out).values.data();
    const std::size_t plane_out = std::size_t(oh) * std::size_t(ow), plane_in = std::size_t(H) * std::size_t(W);
    auto plane = [&](int task) {
      const int n = task / p.out_channels, oc = task % p.out_channels;
      const int first_in = (oc / per_group_out) * per_group_in;
      float* acc = o + std::size_t(task) * plane_out;
      std::fill(acc, acc + plane_out, 0.0f);
      for (int c = 0; c < per_group_in; ++c) {
        const float* src = in + (std::size_t(n) * std::size_t(p.in_channels) + std::size_t(first_in + c)) * plane_in;
        const float* wc = w + (std::size_t(oc) * std::size_t(per_group_in) + std::size_t(c)) * std::size_t(k * k);
        for (int i = 0; i < k; ++i) {
          // Output rows whose tap row y * s + i - pad lies inside the input.
          const int y_lo = std::max(0, (p.pad - i + s - 1) / s), y_hi = std::min(oh - 1, (H - 1 + p.pad - i) / s);
          for (int j = 0; j < k; ++j) {
            const float wv = wc[i * k + j];
            const int x_lo = std::max(0, (p.pad - j + s - 1) / s), x_hi = std::min(ow - 1, (W - 1 + p.pad - j) / s);
            for (int y = y_lo; y <= y_hi; ++y) {
              const float* row = src + std::size_t(y * s + i - p.pad) * std::size_t(W) + std::ptrdiff_t(j - p.pad);
              float* dst = acc + std::size_t(y) * std::size_t(ow);
              if (s == 1) {
                for (int x = x_lo; x <= x_hi; ++x) dst[x] += wv * row[x];
              } else {
                for (int x = x_lo; x <= x_hi; ++x) dst[x] += wv * row[std::ptrdiff_t(x) * s];
              }
            }
          }
        }
      }
      const float bv = b[oc];
      const float* res = r ? r + std::size_t(task) * plane_out : nullptr;
      for (std::size_t i = 0; i < plane_out; ++i) {
        const float v = reference::activate(p.activation, acc[i] + bv);
        acc[i] = res ? v + res[i] : v;
      }
    };
    const int planes = p.count * p.out_channels;
    // Below ~100k multiply-adds a worker's wake-up costs more than it saves (as for xcorr).
    if ((long long)planes * (long long)plane_out * per_group_in * k * k > 100000) {
      run_tasks(arena_, planes, plane);
    } else {
      for (int t = 0; t < planes; ++t) plane(t);
    }
  }

 private:
  Arena& arena_;
};

// Squeeze-excite is a sliver of the network's work: the reference itself, bit for bit.
class CpuSqueezeExcite final : public SqueezeExcite {
 public:
  explicit CpuSqueezeExcite(const Spec& spec) : SqueezeExcite(spec) {}

 protected:
  void record(Stream&, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias, const DeviceTensor& fc2,
              const DeviceTensor& fc2_bias, DeviceTensor& out) override {
    as_cpu(out).values = reference::squeeze_excite(plan(), as_cpu(input).values, as_cpu(fc1).values, as_cpu(fc1_bias).values,
                                                   as_cpu(fc2).values, as_cpu(fc2_bias).values);
  }
};

}  // namespace

std::unique_ptr<Conv2d> make(CpuDevice& device, const Conv2d::Spec& spec) { return std::make_unique<CpuConv2d>(device, spec); }
std::unique_ptr<SqueezeExcite> make(CpuDevice&, const SqueezeExcite::Spec& spec) {
  return std::make_unique<CpuSqueezeExcite>(spec);
}

}  // namespace aquavis::cpu
