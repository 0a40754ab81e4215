// An ONNX model's graph as plain data: the nodes in file order (ONNX stores them topologically sorted),
// their attributes, and the float and int64 initializers. The one place that reads ONNX's protobuf
// (onnx.proto, generated at build time); the network lowering (nano_network.cpp) works on this.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace aquavis::onnx {

struct Attribute {
  std::optional<std::int64_t> i;
  std::optional<float> f;
  std::vector<std::int64_t> ints;
  std::vector<float> floats;
};

struct Node {
  std::string name, op;  // op: "Conv", "Relu", ...
  std::vector<std::string> inputs, outputs;  // an empty input name: an input left out
  std::map<std::string, Attribute> attributes;

  // The attribute's integer(s)/float, or `fallback` when the node has none of that name.
  std::int64_t attr_int(const std::string& key, std::int64_t fallback) const;
  std::vector<std::int64_t> attr_ints(const std::string& key, std::vector<std::int64_t> fallback = {}) const;
  float attr_float(const std::string& key, float fallback) const;
};

struct Tensor {
  std::vector<std::int64_t> dims;
  std::vector<float> floats;        // FLOAT tensors
  std::vector<std::int64_t> ints;   // INT64 tensors
};

struct Graph {
  std::string source;  // for messages: the file, or "the shipped backbone"
  std::vector<Node> nodes;
  std::map<std::string, Tensor> constants;  // initializers and Constant nodes' values, by output name
  std::vector<std::string> inputs;          // graph inputs that are not initializers
  std::vector<std::string> outputs;

  // The constant `name`; throws Error(invalid_argument) naming the graph when there is none.
  const Tensor& constant(const std::string& name) const;
};

// Parses a serialized ModelProto. Throws Error(invalid_argument) naming `source` for bytes that are not
// an ONNX model or hold tensors of types other than float and int64 where the lowering needs values.
Graph parse(std::span<const unsigned char> bytes, const std::string& source);

}  // namespace aquavis::onnx
