// The background models on the CPU backend: the reference's per-pixel code, spread over the cores.
#pragma once
#include <memory>

#include "aquavis/ops/background_model.hpp"
#include "aquavis/reference/background.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

class BackgroundRunner {
 public:
  BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame, Arena& arena);
  void run(ConstImageView frame, ImageView mask);
  reference::BackgroundState& state() { return state_; }
  const reference::BackgroundState& state() const { return state_; }
  const BackgroundParams& params() const { return params_; }
  void set_learning_rate(float rate);

 private:
  BackgroundParams params_;
  reference::BackgroundState state_;
  Arena& arena_;
};

}  // namespace aquavis::cpu
