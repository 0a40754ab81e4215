#include "aquavis/reference/xcorr.hpp"

#include <string>

#include "aquavis/error.hpp"
#include "siam_constants.h"

namespace aquavis::reference {

TensorShape XCorrPlan::template_shape() const {
  const int kernels = mode == XCorrMode::up_channel ? out_channels * channels : channels;
  return {shared_template ? 1 : count, kernels, template_height, template_width};
}
TensorShape XCorrPlan::search_shape() const { return {count, channels, search_height, search_width}; }
TensorShape XCorrPlan::output_shape() const {
  return {count, mode == XCorrMode::up_channel ? out_channels : channels, search_height - template_height + 1,
          search_width - template_width + 1};
}

void validate(const XCorrPlan& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ErrorKind::invalid_argument, "cross-correlation plan: " + what);
  };
  require(p.count >= 1, "count " + std::to_string(p.count) + " < 1");
  require(p.channels >= 1 && p.channels <= AQV_XCORR_MAX_CHANNELS,
          "channels " + std::to_string(p.channels) + " outside [1, " + std::to_string(AQV_XCORR_MAX_CHANNELS) + "]");
  require(p.mode == XCorrMode::depthwise || (p.out_channels >= 1 && p.out_channels * p.channels <= 64 * AQV_XCORR_MAX_CHANNELS),
          "out_channels " + std::to_string(p.out_channels) + " must be >= 1 (and out_channels * channels <= 65536)");
  require(p.template_height >= 1 && p.template_width >= 1 && p.template_height <= AQV_XCORR_MAX_TEMPLATE &&
              p.template_width <= AQV_XCORR_MAX_TEMPLATE,
          "template " + std::to_string(p.template_width) + "x" + std::to_string(p.template_height) + " outside 1.." +
              std::to_string(AQV_XCORR_MAX_TEMPLATE) + " cells per side");
  require(p.search_height >= p.template_height && p.search_width >= p.template_width,
          "search map " + std::to_string(p.search_width) + "x" + std::to_string(p.search_height) +
              " is smaller than the template " + std::to_string(p.template_width) + "x" + std::to_string(p.template_height));
}

std::vector<float> cross_correlate(const XCorrPlan& plan, const std::vector<float>& templ, const std::vector<float>& search) {
  validate(plan);
  const TensorShape ts = plan.template_shape(), ss = plan.search_shape(), os = plan.output_shape();
  if ((long long)templ.size() != ts.elements() || (long long)search.size() != ss.elements())
    throw Error(ErrorKind::invalid_argument, "cross-correlation: got " + std::to_string(templ.size()) + " template and " +
                                                 std::to_string(search.size()) + " search values, the plan needs " +
                                                 std::to_string(ts.elements()) + " and " + std::to_string(ss.elements()));
  const int th = plan.template_height, tw = plan.template_width, sh = plan.search_height, sw = plan.search_width;
  const int C = plan.channels;
  std::vector<float> out(static_cast<std::size_t>(os.elements()));
  auto search_plane = [&](int n, int c) { return search.data() + ((std::size_t)n * C + std::size_t(c)) * std::size_t(sh * sw); };
  auto template_plane = [&](int n, int k) {
    const int tn = plan.shared_template ? 0 : n;
    return templ.data() + ((std::size_t)tn * std::size_t(ts.channels) + std::size_t(k)) * std::size_t(th * tw);
  };
  auto correlate_plane = [&](const float* t, const float* s, int y, int x) {
    float acc = 0.0f;
    for (int i = 0; i < th; ++i)
      for (int j = 0; j < tw; ++j) acc += t[i * tw + j] * s[(y + i) * sw + x + j];
    return acc;
  };
  std::size_t o = 0;
  for (int n = 0; n < os.count; ++n)
    for (int k = 0; k < os.channels; ++k)
      for (int y = 0; y < os.height; ++y)
        for (int x = 0; x < os.width; ++x, ++o) {
          if (plan.mode == XCorrMode::depthwise) {
            out[o] = correlate_plane(template_plane(n, k), search_plane(n, k), y, x);
          } else {
            float acc = 0.0f;
            for (int c = 0; c < C; ++c) acc += correlate_plane(template_plane(n, k * C + c), search_plane(n, c), y, x);
            out[o] = acc;
          }
        }
  return out;
}

}  // namespace aquavis::reference
