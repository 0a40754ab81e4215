// The background models on the CPU backend: the reference's per-pixel updates in vector lanes, spread over
// the cores, on a CPU-private layout of the reference's state (cpu_background.cpp).
#pragma once
#include <memory>
#include <vector>

#include "aquavis/ops/background_model.hpp"
#include "aquavis/reference/background.hpp"
#include "cpu_memory.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

class BackgroundRunner {
 public:
  // Reserves the model's state against `memory` before allocating it.
  BackgroundRunner(const BackgroundParams& params, const ImageDesc& frame, Arena& arena, MemoryBudget& memory);
  void run(ConstImageView frame, ImageView mask);
  // The model in the reference's planes, and back (the state fits: BackgroundModel::write_state checked).
  void read_state(reference::BackgroundState& state) const;
  void write_state(const reference::BackgroundState& state);
  long long frames() const { return shape_.frames; }
  void restart_learning() { shape_.frames = 0; }
  const BackgroundParams& params() const { return params_; }
  void set_learning_rate(float rate);

 private:
  struct AlignedDelete {
    void operator()(float* p) const;
  };
  BackgroundParams params_;
  Reservation memory_;                // the state's bytes, held against the device's budget
  reference::BackgroundState shape_;  // the model's fields and frame count; its planes stay empty
  int lanes_;                         // pixels per block of the layout: the vector width of the build in use
  // The state in blocks of lanes_ pixels: each block holds the reference's K*(2+C) planes for its pixels,
  // one after the other (plane stride lanes_), so a block's state is one contiguous run of memory.
  std::unique_ptr<float[], AlignedDelete> blocks_;
  std::vector<std::uint8_t> packed_in_, packed_out_;  // a padded view's rows, packed
  Arena& arena_;
};

}  // namespace aquavis::cpu
