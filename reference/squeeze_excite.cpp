#include "aquavis/reference/squeeze_excite.hpp"

#include <string>

#include "aquavis/error.hpp"

namespace aquavis::reference {

void validate(const SqueezeExcitePlan& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ErrorKind::invalid_argument, "squeeze-excite plan: " + what);
  };
  require(p.count >= 1 && p.height >= 1 && p.width >= 1, "count and map size must be >= 1");
  require(p.channels >= 1 && p.channels <= AQV_NN_MAX_CHANNELS && p.hidden >= 1 && p.hidden <= AQV_NN_MAX_CHANNELS,
          "channels " + std::to_string(p.channels) + " and hidden units " + std::to_string(p.hidden) + " must be in [1, " +
              std::to_string(AQV_NN_MAX_CHANNELS) + "]");
  require(valid(p.gate) && valid(p.after), "unknown activation");
}

std::vector<float> squeeze_excite(const SqueezeExcitePlan& plan, const std::vector<float>& input,
                                  const std::vector<float>& fc1, const std::vector<float>& fc1_bias,
                                  const std::vector<float>& fc2, const std::vector<float>& fc2_bias) {
  validate(plan);
  const int C = plan.channels, J = plan.hidden, HW = plan.height * plan.width;
  if ((long long)input.size() != plan.input_shape().elements() || (long long)fc1.size() != (long long)J * C ||
      (long long)fc1_bias.size() != J || (long long)fc2.size() != (long long)C * J || (long long)fc2_bias.size() != C)
    throw Error(ErrorKind::invalid_argument, "squeeze-excite: the input or weight sizes do not match the plan " +
                                                 std::to_string(C) + " channels, " + std::to_string(J) + " hidden");
  std::vector<float> out(input.size()), mean(static_cast<std::size_t>(C)), hidden(static_cast<std::size_t>(J));
  for (int n = 0; n < plan.count; ++n) {
    const float* in = input.data() + std::size_t(n) * std::size_t(C) * std::size_t(HW);
    for (int c = 0; c < C; ++c) {
      float sum = 0.0f;
      for (int i = 0; i < HW; ++i) sum += in[std::size_t(c) * std::size_t(HW) + std::size_t(i)];
      mean[std::size_t(c)] = sum / float(HW);
    }
    for (int j = 0; j < J; ++j) {
      float sum = 0.0f;
      for (int c = 0; c < C; ++c) sum += fc1[std::size_t(j) * std::size_t(C) + std::size_t(c)] * mean[std::size_t(c)];
      hidden[std::size_t(j)] = activate(Activation::relu, sum + fc1_bias[std::size_t(j)]);
    }
    for (int c = 0; c < C; ++c) {
      float sum = 0.0f;
      for (int j = 0; j < J; ++j) sum += fc2[std::size_t(c) * std::size_t(J) + std::size_t(j)] * hidden[std::size_t(j)];
      const float gate = activate(plan.gate, sum + fc2_bias[std::size_t(c)]);
      float* dst = out.data() + (std::size_t(n) * std::size_t(C) + std::size_t(c)) * std::size_t(HW);
      const float* src = in + std::size_t(c) * std::size_t(HW);
      for (int i = 0; i < HW; ++i) dst[i] = activate(plan.after, src[i] * gate);
    }
  }
  return out;
}

}  // namespace aquavis::reference
