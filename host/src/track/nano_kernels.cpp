// The nano model on aquavis's kernels (docs/nano.md, "The network on aquavis's kernels"): the ONNX files
// lowered by onnx::Network onto conv2d, squeeze-excite and xcorr ops of the tracker's device. Three
// networks: the backbone planned for the template crop and for the search crop, and the head, whose
// template side (the 1x1 kernel convs and the correlation's kernels) runs once per set_template.
// Per frame: one upload of the search crop, the backbone and the head on the device, one download of
// the 2 + 4 maps.
#include <optional>

#include "aquavis/error.hpp"
#include "nano_model.hpp"
#include "onnx_network.hpp"

namespace aquavis::nano {
namespace {

class KernelEngine final : public Engine {
 public:
  KernelEngine(const ModelFiles& files, Device& device)
      : device_(device),
        backbone_graph_(onnx::parse(files.backbone, "nano model " + files.backbone_name)),
        head_graph_(onnx::parse(files.head, "nano model " + files.head_name)),
        stream_(device.create_stream()) {
    if (backbone_graph_.inputs.size() != 1 || backbone_graph_.outputs.size() != 1)
      throw Error(ErrorKind::invalid_argument, backbone_graph_.source + " must have one input and one output");
    const std::string& in = backbone_graph_.inputs[0];
    template_backbone_.emplace(device, backbone_graph_, std::map<std::string, reference::TensorShape>{{in, {1, 3, kExemplarSize, kExemplarSize}}});
    search_backbone_.emplace(device, backbone_graph_, std::map<std::string, reference::TensorShape>{{in, {1, 3, kInstanceSize, kInstanceSize}}});
    const reference::TensorShape z = template_backbone_->shape(backbone_graph_.outputs[0]);
    const reference::TensorShape x = search_backbone_->shape(backbone_graph_.outputs[0]);
    if (z.height != 8 || z.width != 8 || !(x == reference::TensorShape{1, z.channels, kScoreSize, kScoreSize}))
      throw Error(ErrorKind::invalid_argument, backbone_graph_.source + " must map a 127 px crop to C x 8 x 8 and a 255 px crop to C x 16 x 16, gives " +
                                                   to_string(z) + " and " + to_string(x));
    head_.emplace(device, head_graph_, std::map<std::string, reference::TensorShape>{{"input1", z}, {"input2", x}},
                  std::set<std::string>{"input1"});
    head_->bind_input("input1", template_backbone_->value(backbone_graph_.outputs[0]));
    head_->bind_input("input2", search_backbone_->value(backbone_graph_.outputs[0]));
    for (const std::string& o : head_->outputs()) {
      const reference::TensorShape s = head_->shape(o);
      if (s == reference::TensorShape{1, 2, kScoreSize, kScoreSize}) cls_ = o;
      else if (s == reference::TensorShape{1, 4, kScoreSize, kScoreSize}) loc_ = o;
    }
    if (head_->outputs().size() != 2 || cls_.empty() || loc_.empty())
      throw Error(ErrorKind::invalid_argument, head_graph_.source +
                                                   " must return 2 x 16 x 16 class logits and 4 x 16 x 16 distances");
  }

  void set_template(ConstImageView crop) override {
    const std::vector<float> blob = input_blob(crop);
    device_.upload_tensor(*stream_, blob.data(), template_backbone_->input(backbone_graph_.inputs[0]));
    template_backbone_->enqueue(*stream_);
    head_->prepare_constants(*stream_);  // finishes the stream
    has_template_ = true;
  }

  HeadOutput track(ConstImageView crop) override {
    if (!has_template_) throw Error(ErrorKind::invalid_argument, "nano model: track before set_template");
    const std::vector<float> blob = input_blob(crop);
    device_.upload_tensor(*stream_, blob.data(), search_backbone_->input(backbone_graph_.inputs[0]));
    search_backbone_->enqueue(*stream_);
    head_->enqueue(*stream_);
    HeadOutput out;
    out.cls.resize(2 * kScoreSize * kScoreSize);
    out.loc.resize(4 * kScoreSize * kScoreSize);
    device_.download_tensor(*stream_, head_->value(cls_), out.cls.data());
    device_.download_tensor(*stream_, head_->value(loc_), out.loc.data());
    stream_->finish();
    return out;
  }

  std::vector<float> backbone(ConstImageView crop) override {
    onnx::Network& net = crop.desc.width == kExemplarSize ? *template_backbone_ : *search_backbone_;
    const std::vector<float> blob = input_blob(crop);
    DeviceTensor& in = net.input(backbone_graph_.inputs[0]);
    if (blob.size() != std::size_t(in.shape().elements()))
      throw Error(ErrorKind::invalid_argument, "nano backbone: crops are 127 or 255 px squares, got " + to_string(crop.desc));
    device_.upload_tensor(*stream_, blob.data(), in);
    net.enqueue(*stream_);
    const DeviceTensor& out = net.value(backbone_graph_.outputs[0]);
    std::vector<float> features(std::size_t(out.shape().elements()));
    device_.download_tensor(*stream_, out, features.data());
    stream_->finish();
    return features;
  }

  std::string describe() const override {
    return "aquavis kernels on " + std::string(to_string(device_.info().backend)) + " (" + device_.info().name + "; backbone " +
           search_backbone_->summary() + ", head " + head_->summary() + ")";
  }

 private:
  Device& device_;
  onnx::Graph backbone_graph_, head_graph_;
  std::unique_ptr<Stream> stream_;
  std::optional<onnx::Network> template_backbone_, search_backbone_, head_;
  std::string cls_, loc_;
  bool has_template_ = false;
};

}  // namespace

std::unique_ptr<Engine> make_kernel_engine(const ModelFiles& files, Device& device) {
  return std::make_unique<KernelEngine>(files, device);
}

}  // namespace aquavis::nano
