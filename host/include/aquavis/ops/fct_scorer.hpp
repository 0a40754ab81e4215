// The FCT family: one frame of the Fast Compressive Tracker on the device (reference::fct::run_frame) --
// the frame's 32-bit integral image, the coarse and the fine search (every candidate's features and
// naive-Bayes score, and the argmax), then the training features at the best position: one submission,
// nothing back to the host in between. Checks live in host/src/ops/fct_scorer.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/fct.hpp"

namespace aquavis {

class FctScorer {
 public:
  struct Spec {
    reference::fct::FrameSetup setup;
    int channels = 1;  // of the frames, 1 or 3; the frame size and the target's size are in `setup`
  };
  static constexpr const char* family = "FCT scorer";
  static void check(const Spec& spec);  // 1 or 3 channels, a box inside the frame, a well-formed bank

  virtual ~FctScorer() = default;
  // `frame` is frame_desc(). `terms` may be empty when input.search is false.
  void enqueue(Stream& stream, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
               const reference::fct::FrameInput& input);
  // After stream.wait(): the result of the last enqueue.
  virtual reference::fct::FrameResult collect() = 0;
  const reference::fct::FrameSetup& setup() const { return setup_; }
  const ImageDesc& frame_desc() const { return frame_; }

 protected:
  explicit FctScorer(const Spec& spec);
  virtual void record(Stream& stream, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
                      const reference::fct::FrameInput& input) = 0;

 private:
  reference::fct::FrameSetup setup_;
  ImageDesc frame_;
};

inline std::unique_ptr<FctScorer> make_fct_scorer(Device& device, const reference::fct::FrameSetup& setup, int channels) {
  return make_op<FctScorer>(device, {setup, channels});
}

}  // namespace aquavis
