#include "aquavis/reference/activation.hpp"

namespace aquavis::reference {

std::string_view to_string(Activation a) {
  switch (a) {
    case Activation::none: return "none";
    case Activation::relu: return "relu";
    case Activation::relu6: return "relu6";
    case Activation::hard_swish: return "hard_swish";
    case Activation::hard_sigmoid: return "hard_sigmoid";
    case Activation::sigmoid: return "sigmoid";
    case Activation::exp: return "exp";
  }
  return "unknown";
}

bool valid(Activation a) { return int(a) >= 0 && int(a) < AQV_ACT_COUNT; }

}  // namespace aquavis::reference
