#include "onnx_network.hpp"

#include <cmath>
#include <deque>
#include <numeric>

#include "aquavis/error.hpp"
#include "aquavis/ops/conv2d.hpp"
#include "aquavis/ops/cross_correlation.hpp"
#include "aquavis/ops/squeeze_excite.hpp"

namespace aquavis::onnx {

using reference::Activation;
using reference::TensorShape;

namespace {

struct Value {
  int tensor = -1;
  TensorShape shape;
  bool constant = false;  // derived from constant inputs only
};

struct Step {
  std::unique_ptr<Conv2d> conv;
  std::unique_ptr<SqueezeExcite> se;
  std::unique_ptr<CrossCorrelation> corr;
  std::vector<int> args;  // tensor indices: conv: in, w, b, out[, residual]; se: in, w1, b1, w2, b2, out; corr: t, s, out
  bool constant = false;
};

// A correlation's kernels K [1][C][cells] laid out as the up-channel template [cells][C].
struct CorrKernels {
  int from = -1, to = -1;
  int channels = 0, cells = 0;
};

}  // namespace

struct Network::Impl {
  Device& device;
  const Graph& graph;
  std::unique_ptr<Stream> setup;
  std::vector<std::unique_ptr<DeviceTensor>> owned;
  std::vector<DeviceTensor*> tensors;
  std::map<std::string, Value> values;
  std::map<std::string, int> input_tensors;
  std::vector<Step> steps;
  std::vector<CorrKernels> corr_kernels;
  std::deque<std::vector<float>> staged;  // host values whose upload is in flight during construction
  // Lowering state.
  std::vector<bool> done;
  std::set<std::size_t> pattern;  // Reshape / Transpose nodes a correlation takes whole
  std::map<std::string, std::vector<std::size_t>> consumers;

  Impl(Device& d, const Graph& g) : device(d), graph(g), setup(d.create_stream()) {}

  [[noreturn]] void fail(const Node& node, const std::string& why) const {
    throw Error(ErrorKind::invalid_argument, graph.source + ": node '" + node.name + "' (" + node.op + ") " + why);
  }

  int new_tensor(const TensorShape& shape) {
    owned.push_back(device.create_tensor(shape));
    tensors.push_back(owned.back().get());
    return int(tensors.size() - 1);
  }
  int constant_tensor(const TensorShape& shape, std::vector<float> v) {
    const int t = new_tensor(shape);
    staged.push_back(std::move(v));
    device.upload_tensor(*setup, staged.back().data(), *tensors[std::size_t(t)]);
    return t;
  }
  const Value& value(const Node& node, const std::string& name) const {
    const auto it = values.find(name);
    if (it == values.end()) fail(node, "reads '" + name + "', which is neither an input nor computed before it");
    return it->second;
  }
  // The one node reading `name`, or none when several do or it is a graph output.
  const Node* sole_consumer(const std::string& name, std::size_t* index = nullptr) const {
    for (const std::string& o : graph.outputs)
      if (o == name) return nullptr;
    const auto it = consumers.find(name);
    if (it == consumers.end() || it->second.size() != 1) return nullptr;
    if (index) *index = it->second[0];
    return &graph.nodes[it->second[0]];
  }
  const std::vector<float>& floats(const Node& node, const std::string& name, long long count) const {
    const Tensor& t = graph.constant(name);
    if ((long long)t.floats.size() != count)
      fail(node, "needs " + std::to_string(count) + " float values in '" + name + "', it holds " + std::to_string(t.floats.size()));
    return t.floats;
  }

  // The activation `node` computes, if it is one aquavis fuses.
  bool activation_of(const Node& node, Activation* act) const {
    if (node.op == "Relu") *act = Activation::relu;
    else if (node.op == "HardSwish") *act = Activation::hard_swish;
    else if (node.op == "Sigmoid") *act = Activation::sigmoid;
    else if (node.op == "Exp") *act = Activation::exp;
    else if (node.op == "HardSigmoid") {
      if (std::fabs(node.attr_float("alpha", 0.2f) - AQV_ACT_HARD_SLOPE) > 1e-6f || node.attr_float("beta", 0.5f) != 0.5f) return false;
      *act = Activation::hard_sigmoid;
    } else if (node.op == "Clip") {
      // ReLU6: bounds as attributes (opset < 11) or constant inputs.
      auto bound = [&](std::size_t input, const char* attr, float fallback) {
        if (node.inputs.size() > input && !node.inputs[input].empty()) {
          const Tensor& t = graph.constant(node.inputs[input]);
          return t.floats.size() == 1 ? t.floats[0] : NAN;
        }
        return node.attr_float(attr, fallback);
      };
      if (bound(1, "min", -INFINITY) != 0.0f || bound(2, "max", INFINITY) != 6.0f) return false;
      *act = Activation::relu6;
    } else {
      return false;
    }
    return true;
  }

  void lower(const std::map<std::string, TensorShape>& input_shapes, const std::set<std::string>& constant_inputs) {
    for (const std::string& name : graph.inputs) {
      const auto it = input_shapes.find(name);
      if (it == input_shapes.end())
        throw Error(ErrorKind::invalid_argument, graph.source + ": no shape given for the graph input '" + name + "'");
      const int t = new_tensor(it->second);
      values[name] = {t, it->second, constant_inputs.count(name) > 0};
      input_tensors[name] = t;
    }
    for (std::size_t i = 0; i < graph.nodes.size(); ++i)
      for (const std::string& in : graph.nodes[i].inputs)
        if (!in.empty() && !graph.constants.count(in)) consumers[in].push_back(i);
    done.assign(graph.nodes.size(), false);
    find_correlations();
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
      if (done[i] || pattern.count(i)) continue;
      const Node& node = graph.nodes[i];
      done[i] = true;
      if (node.op == "Conv") lower_conv(node);
      else if (node.op == "GlobalAveragePool") lower_squeeze_excite(node);
      else if (node.op == "MatMul") lower_correlation(node);
      else fail(node, "is not a layer aquavis lowers (see host/src/track/onnx_network.hpp)");
    }
    for (const std::string& o : graph.outputs)
      if (!values.count(o)) throw Error(ErrorKind::invalid_argument, graph.source + ": the graph output '" + o + "' is never computed");
    setup->finish();
    staged.clear();
  }

  void lower_conv(const Node& node) {
    if (node.inputs.size() < 2) fail(node, "has no weights");
    const Value x = value(node, node.inputs[0]);
    const Tensor& w = graph.constant(node.inputs[1]);
    if (w.dims.size() != 4) fail(node, "weights are not [out][in][k][k]");
    const auto kernel = node.attr_ints("kernel_shape", {w.dims[2], w.dims[3]});
    const auto strides = node.attr_ints("strides", {1, 1});
    const auto pads = node.attr_ints("pads", {0, 0, 0, 0});
    const auto dilations = node.attr_ints("dilations", {1, 1});
    if (kernel.size() != 2 || kernel[0] != kernel[1] || strides.size() != 2 || strides[0] != strides[1] || pads.size() != 4 ||
        std::adjacent_find(pads.begin(), pads.end(), std::not_equal_to<>()) != pads.end() || dilations != std::vector<std::int64_t>{1, 1})
      fail(node, "is not a square, undilated convolution with equal strides and padding");
    reference::Conv2dPlan plan;
    plan.count = x.shape.count;
    plan.in_channels = x.shape.channels;
    plan.in_height = x.shape.height;
    plan.in_width = x.shape.width;
    plan.out_channels = int(w.dims[0]);
    plan.groups = int(node.attr_int("group", 1));
    plan.kernel = int(kernel[0]);
    plan.stride = int(strides[0]);
    plan.pad = int(pads[0]);
    if (plan.groups < 1 || w.dims[1] * plan.groups != plan.in_channels) fail(node, "weights do not match its input's channels");
    std::string out = node.outputs[0];
    std::size_t at = 0;
    if (const Node* next = sole_consumer(out, &at); next && activation_of(*next, &plan.activation)) {
      done[at] = true;
      out = next->outputs[0];
    }
    std::string residual;
    if (const Node* next = sole_consumer(out, &at); next && next->op == "Add" && next->inputs.size() == 2) {
      const std::string& other = next->inputs[0] == out ? next->inputs[1] : next->inputs[0];
      const auto it = values.find(other);
      if (it != values.end() && it->second.shape == plan.output_shape()) {
        plan.residual = true;
        residual = other;
        done[at] = true;
        out = next->outputs[0];
      }
    }
    try {
      reference::validate(plan);
    } catch (const Error& e) {
      fail(node, e.what());
    }
    const std::vector<float>& wv = floats(node, node.inputs[1], plan.weight_shape().elements());
    std::vector<float> bias(std::size_t(plan.out_channels), 0.0f);
    if (node.inputs.size() > 2 && !node.inputs[2].empty()) bias = floats(node, node.inputs[2], plan.out_channels);
    Step step;
    step.conv = make_conv2d(device, plan);
    step.constant = x.constant && (residual.empty() || values.at(residual).constant);
    step.args = {x.tensor, constant_tensor(plan.weight_shape(), wv), constant_tensor(plan.bias_shape(), std::move(bias)),
                 new_tensor(plan.output_shape())};
    if (plan.residual) step.args.push_back(values.at(residual).tensor);
    values[out] = {step.args[3], plan.output_shape(), step.constant};
    steps.push_back(std::move(step));
  }

  // Follows the squeeze-excite chain from the pooling node; fails naming the node that breaks it.
  void lower_squeeze_excite(const Node& pool) {
    const std::string& x_name = pool.inputs[0];
    const Value x = value(pool, x_name);
    std::string cur = pool.outputs[0];
    std::size_t at = 0;
    auto next = [&](const char* what) -> const Node& {
      const Node* n = sole_consumer(cur, &at);
      if (!n) fail(pool, std::string("starts a squeeze-excite block whose ") + what + " is missing or shared");
      done[at] = true;
      cur = n->outputs[0];
      return *n;
    };
    auto skip_reshape = [&] {
      if (const Node* n = sole_consumer(cur, &at); n && n->op == "Reshape") {
        done[at] = true;
        cur = n->outputs[0];
      }
    };
    // A fully connected layer: Gemm with transB (W [out][in]) or a 1x1 Conv (W [out][in][1][1]).
    auto fc = [&](const Node& n, int in, std::vector<float>* w, std::vector<float>* b) {
      const bool gemm = n.op == "Gemm" && n.attr_int("transB", 0) == 1 && n.attr_int("transA", 0) == 0 &&
                        n.attr_float("alpha", 1) == 1 && n.attr_float("beta", 1) == 1;
      if (!(gemm || n.op == "Conv") || n.inputs.size() < 3) fail(n, "is not the fully connected layer of a squeeze-excite block");
      const Tensor& wt = graph.constant(n.inputs[1]);
      if (wt.dims.empty() || wt.dims[0] < 1 || wt.floats.size() % std::size_t(wt.dims[0]) != 0 ||
          (long long)(wt.floats.size() / std::size_t(wt.dims[0])) != in)
        fail(n, "weights do not match " + std::to_string(in) + " inputs");
      const int out = int(wt.dims[0]);
      *w = wt.floats;
      *b = floats(n, n.inputs[2], out);
      return out;
    };
    reference::SqueezeExcitePlan plan;
    plan.count = x.shape.count;
    plan.channels = x.shape.channels;
    plan.height = x.shape.height;
    plan.width = x.shape.width;
    std::vector<float> w1, b1, w2, b2;
    skip_reshape();
    plan.hidden = fc(next("first layer"), plan.channels, &w1, &b1);
    Activation act{};
    if (const Node& n = next("ReLU"); !activation_of(n, &act) || act != Activation::relu) fail(n, "is not the squeeze-excite ReLU");
    if (fc(next("second layer"), plan.hidden, &w2, &b2) != plan.channels) fail(pool, "squeeze-excite block does not return to its channels");
    if (const Node& n = next("gate"); !activation_of(n, &plan.gate) || (plan.gate != Activation::hard_sigmoid && plan.gate != Activation::sigmoid))
      fail(n, "is not a hard-sigmoid or sigmoid gate");
    skip_reshape();
    const Node& mul = next("multiply");
    if (mul.op != "Mul" || mul.inputs.size() != 2 || (mul.inputs[0] != x_name && mul.inputs[1] != x_name))
      fail(mul, "does not gate the pooled map");
    if (const Node* n = sole_consumer(cur, &at); n && n->op == "HardSwish") {
      plan.after = Activation::hard_swish;
      done[at] = true;
      cur = n->outputs[0];
    }
    try {
      reference::validate(plan);
    } catch (const Error& e) {
      fail(pool, e.what());
    }
    Step step;
    step.se = make_squeeze_excite(device, plan);
    step.constant = x.constant;
    step.args = {x.tensor,
                 constant_tensor(plan.fc1_shape(), std::move(w1)),
                 constant_tensor(plan.fc1_bias_shape(), std::move(b1)),
                 constant_tensor(plan.fc2_shape(), std::move(w2)),
                 constant_tensor(plan.fc2_bias_shape(), std::move(b2)),
                 new_tensor(plan.output_shape())};
    values[cur] = {step.args[5], plan.output_shape(), step.constant};
    steps.push_back(std::move(step));
  }

  // The producer node of `name`, or none.
  const Node* producer(const std::string& name, std::size_t* index) const {
    for (std::size_t i = 0; i < graph.nodes.size(); ++i)
      for (const std::string& o : graph.nodes[i].outputs)
        if (o == name) {
          *index = i;
          return &graph.nodes[i];
        }
    return nullptr;
  }

  // Marks the Reshape / Transpose nodes of every MatMul correlation, so the walk leaves them to it.
  void find_correlations() {
    for (const Node& mm : graph.nodes) {
      if (mm.op != "MatMul" || mm.inputs.size() != 2) continue;
      std::size_t t = 0, rk = 0, rs = 0, ro = 0;
      const Node* transpose = producer(mm.inputs[0], &t);
      const Node* reshape_k = transpose && transpose->op == "Transpose" ? producer(transpose->inputs[0], &rk) : nullptr;
      const Node* reshape_s = producer(mm.inputs[1], &rs);
      const Node* reshape_out = sole_consumer(mm.outputs[0], &ro);
      if (!reshape_k || reshape_k->op != "Reshape" || !reshape_s || reshape_s->op != "Reshape" || !reshape_out ||
          reshape_out->op != "Reshape" || transpose->attr_ints("perm") != std::vector<std::int64_t>{0, 2, 1})
        fail(mm, "is not the pixel-wise correlation MatMul(Transpose(Reshape(K)), Reshape(S)) -> Reshape");
      pattern.insert({t, rk, rs, ro});
    }
  }

  void lower_correlation(const Node& mm) {
    std::size_t t = 0, rk = 0, rs = 0, ro = 0;
    const Node& transpose = *producer(mm.inputs[0], &t);
    const Node& reshape_k = *producer(transpose.inputs[0], &rk);
    const Node& reshape_s = *producer(mm.inputs[1], &rs);
    const Node& reshape_out = *sole_consumer(mm.outputs[0], &ro);
    const Value k = value(mm, reshape_k.inputs[0]), s = value(mm, reshape_s.inputs[0]);
    if (k.shape.count != 1 || s.shape.count != 1 || k.shape.channels != s.shape.channels)
      fail(mm, "correlates " + to_string(k.shape) + " with " + to_string(s.shape) + ": aquavis needs one map each, of equal channels");
    if (!k.constant) fail(mm, "takes its kernels from inputs that are not constant (the template)");
    reference::XCorrPlan plan;
    plan.mode = reference::XCorrMode::up_channel;
    plan.channels = s.shape.channels;
    plan.out_channels = k.shape.height * k.shape.width;
    plan.search_height = s.shape.height;
    plan.search_width = s.shape.width;
    // The output Reshape must restore the search map's grid: [1, cells, H, W].
    const Tensor& target = graph.constant(reshape_out.inputs.at(1));
    const std::vector<std::int64_t> want = {1, plan.out_channels, plan.search_height, plan.search_width};
    if (target.ints.size() != 4 || !std::equal(want.begin(), want.end(), target.ints.begin(),
                                               [](std::int64_t a, std::int64_t b) { return b == a || b == -1; }))
      fail(reshape_out, "does not reshape the correlation to its search grid");
    Step step;
    step.corr = make_xcorr(device, plan);
    const int templ = new_tensor(plan.template_shape());
    corr_kernels.push_back({k.tensor, templ, plan.channels, plan.out_channels});
    step.constant = s.constant;
    step.args = {templ, s.tensor, new_tensor(plan.output_shape())};
    values[reshape_out.outputs[0]] = {step.args[2], plan.output_shape(), step.constant};
    steps.push_back(std::move(step));
  }

  void run(Stream& stream, const Step& step) {
    auto& a = step.args;
    auto T = [&](std::size_t i) -> DeviceTensor& { return *tensors[std::size_t(a[i])]; };
    if (step.conv) step.conv->enqueue(stream, T(0), T(1), T(2), T(3), a.size() > 4 ? &T(4) : nullptr);
    else if (step.se) step.se->enqueue(stream, T(0), T(1), T(2), T(3), T(4), T(5));
    else step.corr->enqueue(stream, T(0), T(1), T(2));
  }
};

Network::Network(Device& device, const Graph& graph, const std::map<std::string, TensorShape>& input_shapes,
                 const std::set<std::string>& constant_inputs)
    : impl_(std::make_unique<Impl>(device, graph)), outputs_(graph.outputs) {
  impl_->lower(input_shapes, constant_inputs);
}

Network::~Network() = default;

DeviceTensor& Network::input(const std::string& name) {
  const auto it = impl_->input_tensors.find(name);
  if (it == impl_->input_tensors.end()) throw Error(ErrorKind::invalid_argument, impl_->graph.source + " has no input '" + name + "'");
  return *impl_->tensors[std::size_t(it->second)];
}

void Network::bind_input(const std::string& name, const DeviceTensor& tensor) {
  DeviceTensor& own = input(name);
  if (!(tensor.shape() == own.shape()))
    throw Error(ErrorKind::invalid_argument, impl_->graph.source + " input '" + name + "' is " + to_string(own.shape()) + ", got " +
                                                 to_string(tensor.shape()));
  // The steps only read inputs: the const_cast never leads to a write.
  impl_->tensors[std::size_t(impl_->input_tensors.at(name))] = const_cast<DeviceTensor*>(&tensor);
}

const DeviceTensor& Network::value(const std::string& name) const {
  const auto it = impl_->values.find(name);
  if (it == impl_->values.end())
    throw Error(ErrorKind::invalid_argument, impl_->graph.source + ": no value '" + name + "' (fused away, or not in the graph)");
  return *impl_->tensors[std::size_t(it->second.tensor)];
}

void Network::prepare_constants(Stream& stream) {
  for (const Step& step : impl_->steps)
    if (step.constant) impl_->run(stream, step);
  for (const CorrKernels& c : impl_->corr_kernels) {
    std::vector<float> k(std::size_t(c.channels) * std::size_t(c.cells)), t(k.size());
    impl_->device.download_tensor(stream, *impl_->tensors[std::size_t(c.from)], k.data());
    stream.finish();
    for (int ch = 0; ch < c.channels; ++ch)
      for (int cell = 0; cell < c.cells; ++cell)
        t[std::size_t(cell) * std::size_t(c.channels) + std::size_t(ch)] = k[std::size_t(ch) * std::size_t(c.cells) + std::size_t(cell)];
    impl_->device.upload_tensor(stream, t.data(), *impl_->tensors[std::size_t(c.to)]);
    stream.finish();
  }
}

void Network::enqueue(Stream& stream) {
  for (const Step& step : impl_->steps)
    if (!step.constant) impl_->run(stream, step);
}

std::string Network::summary() const {
  int conv = 0, se = 0, corr = 0;
  for (const Step& s : impl_->steps) (s.conv ? conv : s.se ? se : corr)++;
  return std::to_string(conv) + " conv2d, " + std::to_string(se) + " squeeze-excite, " + std::to_string(corr) + " xcorr";
}

}  // namespace aquavis::onnx
