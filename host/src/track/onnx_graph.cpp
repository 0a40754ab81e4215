#include "onnx_graph.hpp"

#include <cstring>
#include <set>

#include "aquavis/error.hpp"
#include "onnx.pb.h"

namespace aquavis::onnx {

std::int64_t Node::attr_int(const std::string& key, std::int64_t fallback) const {
  const auto it = attributes.find(key);
  return it != attributes.end() && it->second.i ? *it->second.i : fallback;
}
std::vector<std::int64_t> Node::attr_ints(const std::string& key, std::vector<std::int64_t> fallback) const {
  const auto it = attributes.find(key);
  return it != attributes.end() && !it->second.ints.empty() ? it->second.ints : fallback;
}
float Node::attr_float(const std::string& key, float fallback) const {
  const auto it = attributes.find(key);
  return it != attributes.end() && it->second.f ? *it->second.f : fallback;
}

const Tensor& Graph::constant(const std::string& name) const {
  const auto it = constants.find(name);
  if (it == constants.end()) throw Error(ErrorKind::invalid_argument, source + ": '" + name + "' is not a constant of the graph");
  return it->second;
}

namespace {

// Raw data is little-endian, as ONNX specifies (and as every host aquavis runs on is).
template <class T>
std::vector<T> values_of(const std::string& raw, const google::protobuf::RepeatedField<T>& typed) {
  if (raw.empty()) return std::vector<T>(typed.begin(), typed.end());
  std::vector<T> v(raw.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), raw.data(), v.size() * sizeof(T));  // memcpy to an empty vector's null is UB
  return v;
}

Tensor tensor_of(const ::onnx::TensorProto& t, const std::string& source) {
  Tensor out;
  out.dims.assign(t.dims().begin(), t.dims().end());
  if (t.data_location() == ::onnx::TensorProto::EXTERNAL)
    throw Error(ErrorKind::invalid_argument, source + ": tensor '" + t.name() + "' keeps its data in an external file; "
                                                      "aquavis reads self-contained ONNX files only");
  // Raw bytes that are not whole values (found by fuzz_onnx_model: 1 to 3 bytes of a float tensor).
  const std::size_t value_bytes = t.data_type() == ::onnx::TensorProto::FLOAT ? sizeof(float)
                                  : t.data_type() == ::onnx::TensorProto::INT64 ? sizeof(std::int64_t) : 1;
  if (t.raw_data().size() % value_bytes != 0)
    throw Error(ErrorKind::invalid_argument, source + ": tensor '" + t.name() + "' has " + std::to_string(t.raw_data().size()) +
                                                 " bytes of raw data, not a whole number of " + std::to_string(value_bytes) + "-byte values");
  switch (t.data_type()) {
    case ::onnx::TensorProto::FLOAT: out.floats = values_of<float>(t.raw_data(), t.float_data()); break;
    case ::onnx::TensorProto::INT64: out.ints = values_of<std::int64_t>(t.raw_data(), t.int64_data()); break;
    default: break;  // other types are kept as shapes only; the lowering names them if it needs values
  }
  return out;
}

}  // namespace

Graph parse(std::span<const unsigned char> bytes, const std::string& source) {
  ::onnx::ModelProto model;
  if (bytes.size() > std::size_t(INT32_MAX) || !model.ParseFromArray(bytes.data(), int(bytes.size())) || !model.has_graph())
    throw Error(ErrorKind::invalid_argument, source + " is not an ONNX model");
  const ::onnx::GraphProto& g = model.graph();
  Graph graph;
  graph.source = source;
  std::set<std::string> initialised;
  for (const ::onnx::TensorProto& t : g.initializer()) {
    graph.constants[t.name()] = tensor_of(t, source);
    initialised.insert(t.name());
  }
  for (const ::onnx::ValueInfoProto& v : g.input())
    if (!initialised.count(v.name())) graph.inputs.push_back(v.name());
  for (const ::onnx::ValueInfoProto& v : g.output()) graph.outputs.push_back(v.name());
  for (const ::onnx::NodeProto& n : g.node()) {
    if (n.op_type() == "Constant") {
      for (const ::onnx::AttributeProto& a : n.attribute())
        if (a.name() == "value" && n.output_size() == 1) graph.constants[n.output(0)] = tensor_of(a.t(), source);
      continue;
    }
    Node node;
    node.name = n.name();
    node.op = n.op_type();
    node.inputs.assign(n.input().begin(), n.input().end());
    node.outputs.assign(n.output().begin(), n.output().end());
    for (const ::onnx::AttributeProto& a : n.attribute()) {
      Attribute& attr = node.attributes[a.name()];
      if (a.has_i()) attr.i = a.i();
      if (a.has_f()) attr.f = a.f();
      attr.ints.assign(a.ints().begin(), a.ints().end());
      attr.floats.assign(a.floats().begin(), a.floats().end());
    }
    graph.nodes.push_back(std::move(node));
  }
  if (graph.nodes.empty()) throw Error(ErrorKind::invalid_argument, source + ": the ONNX graph has no nodes");
  return graph;
}

}  // namespace aquavis::onnx
