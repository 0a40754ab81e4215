// Every op family, once: each backend's registration file (cpu_ops.cpp, vk_ops.cpp, cl_ops.cpp) expands
// AQUAVIS_OP_FAMILIES to declare its makers and fill its OpTable. Adding a family adds one line here;
// a backend that lacks the family's maker then fails to link, naming it.
#pragma once
#include "aquavis/ops/background_model.hpp"
#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/cross_correlation.hpp"
#include "aquavis/ops/debayer.hpp"
#include "aquavis/ops/downscale.hpp"
#include "aquavis/ops/fct_scorer.hpp"
#include "aquavis/ops/mask_regions.hpp"
#include "aquavis/ops/msrcr.hpp"
#include "aquavis/ops/remap.hpp"
#include "aquavis/ops/siam_features.hpp"
#include "aquavis/ops/squeeze_excite.hpp"
#include "aquavis/ops/stereo_matcher.hpp"

#define AQUAVIS_OP_FAMILIES(X) \
  X(Msrcr)                     \
  X(BackgroundModel)           \
  X(MaskRegions)               \
  X(Downscale)                 \
  X(FctScorer)                 \
  X(CrossCorrelation)          \
  X(SiamFeatures)              \
  X(Conv2d)                    \
  X(SqueezeExcite)             \
  X(Remap)                     \
  X(Debayer)                   \
  X(StereoMatcher)

// Inside a backend's namespace: declares `std::unique_ptr<Op> make(DeviceType&, const Op::Spec&)` for
// every family, and defines `const OpTable& op_table()` whose makers cast the Device to DeviceType.
#define AQUAVIS_DECLARE_OP_MAKER(Op) std::unique_ptr<Op> make(AQUAVIS_BACKEND_DEVICE& device, const Op::Spec& spec);
#define AQUAVIS_REGISTER_OP_MAKER(Op)                                                   \
  table.add<Op>([](Device& device, const Op::Spec& spec) -> std::unique_ptr<Op> {      \
    return make(static_cast<AQUAVIS_BACKEND_DEVICE&>(device), spec);                    \
  });
#define AQUAVIS_DEFINE_OP_TABLE()                         \
  AQUAVIS_OP_FAMILIES(AQUAVIS_DECLARE_OP_MAKER)           \
  const OpTable& op_table() {                             \
    static const OpTable registered = [] {                \
      OpTable table;                                      \
      AQUAVIS_OP_FAMILIES(AQUAVIS_REGISTER_OP_MAKER)      \
      return table;                                       \
    }();                                                  \
    return registered;                                    \
  }
