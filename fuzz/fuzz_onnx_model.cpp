// ONNX models (track --model DIR: the nano tracker's backbone and head): onnx::parse, the one reader of
// ONNX's protobuf, from bytes, then the attribute and constant look-ups the lowering makes.
#include <cstdint>
#include <span>

#include "aquavis/error.hpp"
#include "onnx_graph.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const aquavis::onnx::Graph g = aquavis::onnx::parse(std::span<const unsigned char>(data, size), "fuzz.onnx");
    for (const auto& node : g.nodes) {
      (void)node.attr_int("group", 1);
      (void)node.attr_ints("pads");
      (void)node.attr_float("alpha", 0.0f);
      for (const auto& input : node.inputs)
        if (g.constants.count(input)) (void)g.constant(input);
    }
  } catch (const aquavis::Error&) {
  }
  return 0;
}
