#include "cpu_background.hpp"

#include "aquavis/error.hpp"

namespace aquavis::cpu {

BackgroundRunner::BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame)
    : params_(params), state_(reference::make_background_state(params, frame)) {
  if (frame.format != PixelFormat::u8) throw Error(ErrorKind::invalid_argument, "background frames must be 8-bit");
}

void BackgroundRunner::set_learning_rate(float rate) {
  BackgroundParams p = params_;
  p.learning_rate = rate;
  validate(p);
  params_ = p;
}

void BackgroundRunner::run(ConstImageView frame, ImageView mask) {
  auto& s = state_;
  const reference::BackgroundConstants k = reference::background_constants(params_, s.channels, s.frames + 1);
  const std::size_t n = s.pixels();
  const bool gmm = params_.method == BackgroundMethod::gmm;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < s.height; ++y) {
    const std::uint8_t* in = frame.row(y);
    std::uint8_t* out = mask.row(y);
    float x[3];
    for (int xx = 0; xx < s.width; ++xx) {
      const std::size_t i = std::size_t(y) * std::size_t(s.width) + std::size_t(xx);
      for (int c = 0; c < s.channels; ++c) x[c] = float(in[xx * s.channels + c]);
      const bool fg = gmm ? reference::gmm_pixel(&s.weight[i], &s.variance[i], &s.mean[i], n, x, k)
                          : reference::gbm_pixel(&s.weight[i], &s.variance[i], &s.mean[i], n, x, k);
      out[xx] = fg ? 255 : 0;
    }
  }
  if (k.alpha > 0.0f) ++s.frames;
}

}  // namespace aquavis::cpu
