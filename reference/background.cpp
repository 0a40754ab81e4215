#include <algorithm>
#include <string>
#include <utility>

#include "aquavis/error.hpp"
#include "aquavis/reference/background.hpp"

namespace aquavis::reference {

BackgroundConstants background_constants(const BackgroundParams& p, int channels, long long frame_number) {
  validate(p);
  BackgroundConstants k;
  k.method = p.method == BackgroundMethod::gmm ? AQV_BG_METHOD_GMM : AQV_BG_METHOD_GBM;
  k.components = p.method == BackgroundMethod::gmm ? p.components : 1;
  k.channels = channels;
  const double n = double(std::max<long long>(frame_number, 1));
  k.alpha = p.learning_rate >= 0.0f ? p.learning_rate : float(1.0 / std::min(n, double(p.history)));
  k.match2 = float(double(p.match_sigmas) * double(p.match_sigmas));
  k.ratio = p.background_ratio;
  k.var0 = float(channels * double(p.initial_sigma) * double(p.initial_sigma));
  k.var_min = float(channels * double(p.min_sigma) * double(p.min_sigma));
  k.weight0 = p.initial_weight;
  k.foreground_factor = p.foreground_rate_factor;
  k.shadows = p.shadows;
  k.shadow_tau = p.shadow_tau;
  k.shadow_label = p.shadow_label;
  return k;
}

BackgroundState make_background_state(const BackgroundParams& p, const ImageDesc& frame) {
  validate(p);
  if (frame.width < 1 || frame.height < 1)
    throw Error(ErrorKind::invalid_argument, "background model: zero-sized frame (" + to_string(frame) + ")");
  if (frame.channels != 1 && frame.channels != 3)
    throw Error(ErrorKind::invalid_argument, "background model takes 1 or 3 channels, got " + std::to_string(frame.channels));
  BackgroundState s;
  s.width = frame.width;
  s.height = frame.height;
  s.channels = frame.channels;
  s.components = p.method == BackgroundMethod::gmm ? p.components : 1;
  const std::size_t n = s.pixels();
  s.weight.assign(std::size_t(s.components) * n, 0.0f);
  // Free components (weight 0) carry var0, so that the fitness comparison w_a^2 var_b > w_b^2 var_a
  // always ranks them last.
  s.variance.assign(std::size_t(s.components) * n, background_constants(p, s.channels, 1).var0);
  s.mean.assign(std::size_t(s.components * s.channels) * n, 0.0f);
  return s;
}

void shape_background_state(BackgroundState& s, const ImageDesc& frame, int components, long long frames) {
  s.width = frame.width;
  s.height = frame.height;
  s.channels = frame.channels;
  s.components = components;
  s.frames = frames;
  const std::size_t n = s.pixels();
  s.weight.resize(std::size_t(components) * n);
  s.variance.resize(std::size_t(components) * n);
  s.mean.resize(std::size_t(components * frame.channels) * n);
}

void check_background_state_fits(const BackgroundState& given, const ImageDesc& frame, int components) {
  std::string differs;
  auto check = [&](const char* what, long long got, long long want) {
    if (got != want)
      differs += std::string(differs.empty() ? "" : ", ") + what + " " + std::to_string(got) + " (the model's: " +
                 std::to_string(want) + ")";
  };
  check("width", given.width, frame.width);
  check("height", given.height, frame.height);
  check("channels", given.channels, frame.channels);
  check("components", given.components, components);
  if (differs.empty()) {
    const long long n = static_cast<long long>(frame.width) * frame.height;
    check("weight floats", static_cast<long long>(given.weight.size()), components * n);
    check("variance floats", static_cast<long long>(given.variance.size()), components * n);
    check("mean floats", static_cast<long long>(given.mean.size()), components * frame.channels * n);
  }
  if (!differs.empty())
    throw Error(ErrorKind::invalid_argument, "background state does not fit the model of " + to_string(frame) + ": " + differs);
}

void background_update(const BackgroundParams& p, BackgroundState& s, ConstImageView frame, ImageView mask) {
  check_view(frame, "background frame");
  check_view(mask, "background mask");
  const ImageDesc want{s.width, s.height, s.channels, PixelFormat::u8};
  if (!(frame.desc == want))
    throw Error(ErrorKind::invalid_argument, "background frame is " + to_string(frame.desc) + ", the model is " + to_string(want));
  if (!(mask.desc == ImageDesc{s.width, s.height, 1, PixelFormat::u8}))
    throw Error(ErrorKind::invalid_argument, "background mask is " + to_string(mask.desc) + ", expected one 8-bit channel");
  const BackgroundConstants k = background_constants(p, s.channels, s.frames + 1);
  const std::size_t n = s.pixels();
  float x[3];
  for (int y = 0; y < s.height; ++y)
    for (int xx = 0; xx < s.width; ++xx) {
      const std::size_t i = std::size_t(y) * std::size_t(s.width) + std::size_t(xx);
      for (int c = 0; c < s.channels; ++c) x[c] = float(frame.row(y)[xx * s.channels + c]);
      mask.row(y)[xx] = background_pixel(&s.weight[i], &s.variance[i], &s.mean[i], n, x, k);
    }
  if (k.alpha > 0.0f) ++s.frames;
}

}  // namespace aquavis::reference
