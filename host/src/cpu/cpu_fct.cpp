// The FCT family on the CPU backend: the reference itself -- one frame is ~0.5 ms at 320x240 on one core
// (~570 samples x 100 features).
#include "aquavis/ops/fct_scorer.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {
namespace {

class CpuFctScorer final : public FctScorer {
 public:
  explicit CpuFctScorer(const Spec& spec) : FctScorer(spec) {}
  reference::fct::FrameResult collect() override { return last_; }

 protected:
  void record(Stream&, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
              const reference::fct::FrameInput& input) override {
    last_ = reference::fct::run_frame(setup(), reference::fct::integral_image(as_cpu(frame).pixels.view()), terms, input);
  }

 private:
  reference::fct::FrameResult last_;
};

}  // namespace

std::unique_ptr<FctScorer> make(CpuDevice&, const FctScorer::Spec& spec) { return std::make_unique<CpuFctScorer>(spec); }

}  // namespace aquavis::cpu
