// An ONNX graph of MobileNet-style layers lowered onto aquavis's op families and run on any device:
// the learned tracker's networks on the CPU, Vulkan and OpenCL backends alike (docs/nano.md, "The network
// on aquavis's kernels"). The lowering, per node in file order:
//   Conv [-> Relu | Clip(0, 6) | HardSwish | HardSigmoid | Sigmoid | Exp] [-> Add with an earlier value]
//       one conv2d (activation and residual fused when the intermediate feeds nothing else)
//   GlobalAveragePool -> [Reshape] -> Gemm | 1x1 Conv -> Relu -> Gemm | 1x1 Conv -> HardSigmoid | Sigmoid
//       -> [Reshape] -> Mul with the pooled map [-> HardSwish]
//       one squeeze-excite
//   MatMul(Transpose(Reshape(K)), Reshape(S)) -> Reshape: the pixel-wise correlation of NanoTrack's head
//       one up-channel cross-correlation with 1 x 1 kernels, K's cells as the kernels
// Anything else is a clear error naming the node. Weights are read from the graph and uploaded once.
#pragma once
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "aquavis/device.hpp"
#include "onnx_graph.hpp"

namespace aquavis::onnx {

class Network {
 public:
  // Lowers `graph` for inputs of these shapes onto `device`. Inputs named in `constant_inputs` change
  // rarely (a tracker's template): the steps that depend on them alone run in prepare_constants().
  // Throws Error(invalid_argument) naming the graph and the node that cannot be lowered.
  Network(Device& device, const Graph& graph, const std::map<std::string, reference::TensorShape>& input_shapes,
          const std::set<std::string>& constant_inputs = {});
  ~Network();
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;

  // The network's own tensor for a graph input, to upload into.
  DeviceTensor& input(const std::string& name);
  // Reads the graph input from `tensor` (another network's output, say) instead; it must outlive this.
  void bind_input(const std::string& name, const DeviceTensor& tensor);
  // A graph output, or any named value of the graph that the lowering kept (not fused away).
  const DeviceTensor& value(const std::string& name) const;
  reference::TensorShape shape(const std::string& name) const { return value(name).shape(); }
  const std::vector<std::string>& outputs() const { return outputs_; }

  // Runs the steps that depend on the constant inputs only, then lays the correlation kernels out for
  // the cross-correlation op (on the host: waits for the stream).
  void prepare_constants(Stream& stream);
  // Records every other step.
  void enqueue(Stream& stream);

  // "24 conv2d, 6 squeeze-excite, 2 xcorr", for logs.
  std::string summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> outputs_;
};

}  // namespace aquavis::onnx
