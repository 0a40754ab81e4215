// NanoTrack v2's two networks through OpenCV DNN on the host CPU (docs/nano.md): the backbone maps a
// 127 px template crop to 48 x 8 x 8 and a 255 px search crop to 48 x 16 x 16; the head correlates the
// two into class logits 2 x 16 x 16 and l, t, r, b distances 4 x 16 x 16.
#pragma once
#include <filesystem>
#include <memory>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::nano {

constexpr int kExemplarSize = 127, kInstanceSize = 255;  // the crops the model was trained on
constexpr int kScoreSize = 16, kStride = 16;              // the head's grid

struct HeadOutput {
  std::vector<float> cls;  // [2][16][16] logits, channel 1 the target
  std::vector<float> loc;  // [4][16][16] l, t, r, b in search-crop pixels
};

class Model {
 public:
  // `dir` empty: the shipped model, embedded at build time. Otherwise a folder holding
  // nanotrack_backbone*.onnx and nanotrack_head*.onnx; a head that OpenCV 4.6 refuses is prepared
  // (scripts/prepare_nanotrack.py, through python3) into a temporary file first. Throws Error(io) for a
  // missing or unreadable folder or file, Error(invalid_argument) for a model that does not load or
  // maps the crops to other shapes, naming the file; Error(invalid_argument) in a build without DNN.
  explicit Model(const std::filesystem::path& dir);
  ~Model();
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;

  // The template's features are kept for every later search. Crops: 8-bit B,G,R of the sizes above.
  void set_template(ConstImageView crop);
  HeadOutput track(ConstImageView crop);
  // Where the model came from, for messages: the folder or "the shipped NanoTrack v2".
  const std::string& source() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aquavis::nano
