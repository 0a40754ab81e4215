// The background-model family's checks, for every backend (with reference::make_background_state's
// messages).
#include "aquavis/ops/background_model.hpp"

#include "aquavis/reference/background.hpp"

namespace aquavis {

void BackgroundModel::check(const Spec& spec) {
  validate(spec.params);
  const ImageDesc& frame = spec.frame;
  if (frame.width < 1 || frame.height < 1)
    throw Error(ErrorKind::invalid_argument, "background model: zero-sized frame (" + to_string(frame) + ")");
  if (frame.channels != 1 && frame.channels != 3)
    throw Error(ErrorKind::invalid_argument, "background model takes 1 or 3 channels, got " + std::to_string(frame.channels));
  if (frame.format != PixelFormat::u8) throw Error(ErrorKind::invalid_argument, "background frames must be 8-bit");
}

int BackgroundModel::components() const { return params_.method == BackgroundMethod::gmm ? params_.components : 1; }

void BackgroundModel::enqueue(Stream& stream, const DeviceImage& frame, DeviceImage& mask) {
  const ImageDesc mask_desc{frame_.width, frame_.height, 1, PixelFormat::u8};
  if (!(frame.desc() == frame_) || !(mask.desc() == mask_desc))
    throw Error(ErrorKind::invalid_argument, "background images are " + to_string(frame.desc()) + " -> " + to_string(mask.desc()) +
                                                 ", the model expects " + to_string(frame_) + " -> " + to_string(mask_desc));
  record(stream, frame, mask);
}

void BackgroundModel::write_state(Stream& stream, const reference::BackgroundState& state) {
  reference::check_background_state_fits(state, frame_, components());
  record_write_state(stream, state);
}

void BackgroundModel::set_learning_rate(float rate) {
  BackgroundParams p = params_;
  p.learning_rate = rate;
  validate(p);
  params_ = p;
  apply_learning_rate(rate);
}

}  // namespace aquavis
