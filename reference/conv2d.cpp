#include "aquavis/reference/conv2d.hpp"

#include <string>

#include "aquavis/error.hpp"

namespace aquavis::reference {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw Error(ErrorKind::invalid_argument, "convolution plan: " + what);
}
std::string str(int v) { return std::to_string(v); }
}  // namespace

void validate(const Conv2dPlan& p) {
  require(p.count >= 1 && p.in_height >= 1 && p.in_width >= 1,
          "count and input size must be >= 1, got " + str(p.count) + " x " + str(p.in_width) + "x" + str(p.in_height));
  require(p.in_channels >= 1 && p.in_channels <= AQV_NN_MAX_CHANNELS && p.out_channels >= 1 && p.out_channels <= AQV_NN_MAX_CHANNELS,
          "channels " + str(p.in_channels) + " -> " + str(p.out_channels) + " outside [1, " + str(AQV_NN_MAX_CHANNELS) + "]");
  require(p.groups >= 1 && p.in_channels % p.groups == 0 && p.out_channels % p.groups == 0,
          "groups " + str(p.groups) + " must divide the channels " + str(p.in_channels) + " -> " + str(p.out_channels));
  require(p.kernel >= 1 && p.kernel <= AQV_CONV_MAX_KERNEL, "kernel " + str(p.kernel) + " outside 1.." + str(AQV_CONV_MAX_KERNEL));
  require(p.stride >= 1 && p.stride <= AQV_CONV_MAX_STRIDE, "stride " + str(p.stride) + " outside 1.." + str(AQV_CONV_MAX_STRIDE));
  require(p.pad >= 0 && p.pad < p.kernel, "pad " + str(p.pad) + " must be in [0, kernel " + str(p.kernel) + ")");
  require(p.in_height + 2 * p.pad >= p.kernel && p.in_width + 2 * p.pad >= p.kernel,
          "kernel " + str(p.kernel) + " is larger than the padded input " + str(p.in_width + 2 * p.pad) + "x" + str(p.in_height + 2 * p.pad));
  require(valid(p.activation), "unknown activation " + str(int(p.activation)));
}

std::vector<float> conv2d(const Conv2dPlan& plan, const std::vector<float>& input, const std::vector<float>& weights,
                          const std::vector<float>& bias, const std::vector<float>& residual) {
  validate(plan);
  const TensorShape is = plan.input_shape(), ws = plan.weight_shape(), os = plan.output_shape();
  const long long want_residual = plan.residual ? os.elements() : 0;
  if ((long long)input.size() != is.elements() || (long long)weights.size() != ws.elements() ||
      (long long)bias.size() != plan.out_channels || (long long)residual.size() != want_residual)
    throw Error(ErrorKind::invalid_argument,
                "convolution: got " + std::to_string(input.size()) + " input, " + std::to_string(weights.size()) + " weight, " +
                    std::to_string(bias.size()) + " bias and " + std::to_string(residual.size()) + " residual values, the plan needs " +
                    std::to_string(is.elements()) + ", " + std::to_string(ws.elements()) + ", " + str(plan.out_channels) + " and " +
                    std::to_string(want_residual));
  const int per_group_in = plan.in_channels / plan.groups, per_group_out = plan.out_channels / plan.groups;
  const int k = plan.kernel, H = plan.in_height, W = plan.in_width;
  std::vector<float> out(static_cast<std::size_t>(os.elements()));
  std::size_t o_at = 0;
  for (int n = 0; n < os.count; ++n)
    for (int o = 0; o < os.channels; ++o) {
      const int first_in = (o / per_group_out) * per_group_in;
      for (int y = 0; y < os.height; ++y)
        for (int x = 0; x < os.width; ++x, ++o_at) {
          float sum = 0.0f;
          for (int c = 0; c < per_group_in; ++c) {
            const float* plane = input.data() + ((std::size_t)n * std::size_t(plan.in_channels) + std::size_t(first_in + c)) * std::size_t(H * W);
            const float* w = weights.data() + ((std::size_t)o * std::size_t(per_group_in) + std::size_t(c)) * std::size_t(k * k);
            for (int i = 0; i < k; ++i) {
              const int sy = y * plan.stride + i - plan.pad;
              if (sy < 0 || sy >= H) continue;
              for (int j = 0; j < k; ++j) {
                const int sx = x * plan.stride + j - plan.pad;
                if (sx < 0 || sx >= W) continue;
                sum += w[i * k + j] * plane[sy * W + sx];
              }
            }
          }
          float v = activate(plan.activation, sum + bias[std::size_t(o)]);
          if (plan.residual) v += residual[o_at];
          out[o_at] = v;
        }
    }
  return out;
}

}  // namespace aquavis::reference
