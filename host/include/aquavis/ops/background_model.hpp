// The background-model family: a per-pixel GMM or GBM (reference/background.hpp) for one frame size. Its
// state lives on the device and is never copied back per frame; read_state/write_state are for tests and
// for moving a model between devices. Checks live in host/src/ops/background_model.cpp.
#pragma once
#include <memory>

#include "aquavis/background_params.hpp"
#include "aquavis/op_table.hpp"

namespace aquavis {

namespace reference {
struct BackgroundState;
}

class BackgroundModel {
 public:
  struct Spec {
    BackgroundParams params;
    ImageDesc frame;
  };
  static constexpr const char* family = "background model";
  static void check(const Spec& spec);  // valid params, a non-empty 8-bit frame of 1 or 3 channels

  virtual ~BackgroundModel() = default;
  // Records the update of the model with `frame` and the classification into `mask` (w x h x 1 u8,
  // 255 = foreground). The frame's learning rate is fixed when this is called.
  void enqueue(Stream& stream, const DeviceImage& frame, DeviceImage& mask);
  // Records the download of the model into `state` (resized), valid after stream.wait().
  virtual void enqueue_read_state(Stream& stream, reference::BackgroundState& state) = 0;
  // Replaces the model with `state` (same size, channels and components), uploaded before the next update.
  void write_state(Stream& stream, const reference::BackgroundState& state);
  // < 0: automatic (1 / min(n, history)); 0: frozen; > 0: fixed. Applies from the next enqueue.
  void set_learning_rate(float rate);
  virtual long long frames_learned() const = 0;
  // Starts the warm-start schedule again (alpha = 1 / min(n, history) from n = 1): the next frame that
  // learns replaces the model. For the global-change guard; no effect on a fixed or frozen rate.
  virtual void restart_learning() = 0;
  const ImageDesc& frame_desc() const { return frame_; }
  const BackgroundParams& params() const { return params_; }
  int components() const;  // per pixel: params().components for the GMM, 1 for the GBM

 protected:
  explicit BackgroundModel(const Spec& spec) : params_(spec.params), frame_(spec.frame) {}
  virtual void record(Stream& stream, const DeviceImage& frame, DeviceImage& mask) = 0;
  virtual void record_write_state(Stream& stream, const reference::BackgroundState& state) = 0;
  // Called after params() holds the new (checked) rate.
  virtual void apply_learning_rate(float rate) = 0;

 private:
  BackgroundParams params_;
  ImageDesc frame_;
};

inline std::unique_ptr<BackgroundModel> make_background_model(Device& device, const BackgroundParams& params,
                                                              const ImageDesc& frame) {
  return make_op<BackgroundModel>(device, {params, frame});
}

}  // namespace aquavis
