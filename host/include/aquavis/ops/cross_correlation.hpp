// The cross-correlation family: batched correlation of template maps with search maps
// (reference::cross_correlate), planned for one set of shapes -- depthwise or up-channel, one template
// per search map or one shared by all. Checks live in host/src/ops/cross_correlation.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/xcorr.hpp"

namespace aquavis {

class CrossCorrelation {
 public:
  struct Spec {
    reference::XCorrPlan plan;
  };
  static constexpr const char* family = "cross-correlation";
  static void check(const Spec& spec);  // reference::validate(plan)

  virtual ~CrossCorrelation() = default;
  // `templ`, `search`, `out` have the plan's template_shape(), search_shape() and output_shape().
  void enqueue(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out);
  const reference::XCorrPlan& plan() const { return plan_; }

 protected:
  explicit CrossCorrelation(const Spec& spec) : plan_(spec.plan) {}
  virtual void record(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) = 0;

 private:
  reference::XCorrPlan plan_;
};

inline std::unique_ptr<CrossCorrelation> make_xcorr(Device& device, const reference::XCorrPlan& plan) {
  return make_op<CrossCorrelation>(device, {plan});
}

}  // namespace aquavis
