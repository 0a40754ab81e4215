// NanoTrack v2's two networks (docs/nano.md): the backbone maps a 127 px template crop to 48 x 8 x 8 and a
// 255 px search crop to 48 x 16 x 16; the head correlates the two into class logits 2 x 16 x 16 and
// l, t, r, b distances 4 x 16 x 16. Two engines run them: OpenCV DNN on the host CPU (nano_model.cpp,
// the reference path), and aquavis's own kernels on any device (nano_kernels.cpp, onnx_network.hpp).
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "aquavis/device.hpp"
#include "aquavis/image.hpp"
#include "aquavis/nano_params.hpp"

namespace aquavis::nano {

constexpr int kExemplarSize = 127, kInstanceSize = 255;  // the crops the model was trained on
constexpr int kScoreSize = 16, kStride = 16;              // the head's grid

struct HeadOutput {
  std::vector<float> cls;  // [2][16][16] logits, channel 1 the target
  std::vector<float> loc;  // [4][16][16] l, t, r, b in search-crop pixels
};

// The model's two ONNX files as bytes, with names for messages.
struct ModelFiles {
  std::string source;  // the folder, or "the shipped NanoTrack v2"
  std::string backbone_name, head_name;
  std::vector<unsigned char> backbone, head;
  std::filesystem::path head_path;  // empty for the shipped model
};

// `dir` empty: the shipped model, embedded at build time. Otherwise a folder holding
// nanotrack_backbone*.onnx and nanotrack_head*.onnx. Throws Error(io) for a missing or unreadable folder
// or file, Error(invalid_argument) for a folder without the two files.
ModelFiles read_model_files(const std::filesystem::path& dir);

// One engine's networks; the template's features are kept for every later search.
class Engine {
 public:
  virtual ~Engine() = default;
  virtual void set_template(ConstImageView crop) = 0;  // 8-bit B,G,R, kExemplarSize square
  virtual HeadOutput track(ConstImageView crop) = 0;   // 8-bit B,G,R, kInstanceSize square
  // The backbone's features of a template- or search-sized crop, [C][8][8] or [C][16][16]: the parity
  // checks between engines (docs/numerics.md, "The nano networks").
  virtual std::vector<float> backbone(ConstImageView crop) = 0;
  // "OpenCV DNN on the CPU", "aquavis kernels on vulkan0 (llvmpipe)": for logs and the JSONL.
  virtual std::string describe() const = 0;
};

// OpenCV DNN on the host CPU; a head OpenCV 4.6 refuses is prepared (scripts/prepare_nanotrack.py,
// through python3) first. Throws Error(invalid_argument) for a model that does not load or maps the crops
// to other shapes, naming the file, and in a build without DNN.
std::unique_ptr<Engine> make_opencv_engine(const ModelFiles& files);
// aquavis's kernels on `device` (every backend). Throws Error(invalid_argument) naming the file and the
// node for a graph the lowering does not support or shapes other than the model's.
std::unique_ptr<Engine> make_kernel_engine(const ModelFiles& files, Device& device);

// The engine `choice` names on `device` (NanoEngine::automatic: see nano_params.hpp).
std::unique_ptr<Engine> make_engine(const ModelFiles& files, NanoEngine choice, Device& device);

// The crop as the networks' input: float [1][3][h][w], channels B, G, R, values 0..255 (no mean, no scale).
std::vector<float> input_blob(ConstImageView crop);

}  // namespace aquavis::nano
