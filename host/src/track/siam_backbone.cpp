#include "aquavis/siam_backbone.hpp"

#if AQUAVIS_HAS_DNN
#include <opencv2/dnn.hpp>
#endif
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "aquavis/error.hpp"

namespace aquavis {

#if AQUAVIS_HAS_DNN
struct OnnxBackbone::Impl {
  std::filesystem::path path;
  cv::dnn::Net net;
};

OnnxBackbone::OnnxBackbone(const std::filesystem::path& model) : impl_(std::make_unique<Impl>()) {
  impl_->path = model;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model, ec))
    throw Error(ErrorKind::io, "siam backbone " + model.string() + ": no such file");
  try {
    impl_->net = cv::dnn::readNetFromONNX(model.string());
  } catch (const cv::Exception& e) {
    throw Error(ErrorKind::invalid_argument, "siam backbone " + model.string() + " is not an ONNX model OpenCV can run: " + e.msg);
  }
  if (impl_->net.empty()) throw Error(ErrorKind::invalid_argument, "siam backbone " + model.string() + " has no layers");
  impl_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

#else
// Built without OpenCV dnn (AQUAVIS_WITH_DNN=OFF): asking for a backbone is an error, whatever the file.
struct OnnxBackbone::Impl {
  std::filesystem::path path;
};

OnnxBackbone::OnnxBackbone(const std::filesystem::path& model) {
  throw Error(ErrorKind::invalid_argument, "siam backbone " + model.string() +
                                               ": aquavis was built without OpenCV dnn (AQUAVIS_WITH_DNN=OFF), so it "
                                               "cannot run ONNX backbones; use the hand-made features (track.siam.backbone_onnx \"\")");
}
#endif

OnnxBackbone::~OnnxBackbone() = default;
OnnxBackbone::OnnxBackbone(OnnxBackbone&&) noexcept = default;
OnnxBackbone& OnnxBackbone::operator=(OnnxBackbone&&) noexcept = default;
const std::filesystem::path& OnnxBackbone::path() const { return impl_->path; }

#if AQUAVIS_HAS_DNN
FeatureMaps OnnxBackbone::features(ConstImageView crop) {
  check_view(crop, "backbone crop");
  const cv::Mat pixels(crop.desc.height, crop.desc.width, CV_8UC(crop.desc.channels), const_cast<std::uint8_t*>(crop.data), crop.stride_bytes);
  cv::Mat out;
  try {
    impl_->net.setInput(cv::dnn::blobFromImage(pixels, 1.0, cv::Size(), cv::Scalar(), false, false, CV_32F));
    out = impl_->net.forward();
  } catch (const cv::Exception& e) {
    throw Error(ErrorKind::invalid_argument, "siam backbone " + impl_->path.string() + " failed on a " + to_string(crop.desc) + " crop: " + e.msg);
  }
  if (out.dims != 4 || out.size[0] != 1 || out.type() != CV_32F)
    throw Error(ErrorKind::invalid_argument, "siam backbone " + impl_->path.string() + " must return one 1 x C x h x w float map, got " +
                                                 std::to_string(out.dims) + " dimensions");
  FeatureMaps maps;
  maps.channels = out.size[1];
  maps.height = out.size[2];
  maps.width = out.size[3];
  const float* p = out.ptr<float>();
  maps.values.assign(p, p + std::size_t(maps.channels) * std::size_t(maps.height) * std::size_t(maps.width));
  return maps;
}

#else
FeatureMaps OnnxBackbone::features(ConstImageView) {
  throw Error(ErrorKind::invalid_argument, "aquavis was built without OpenCV dnn (AQUAVIS_WITH_DNN=OFF)");
}
#endif

HostImage crop_pixels(ConstImageView frame, const reference::siam::CropWindow& crop, reference::siam::FillColour fill, int samples) {
  check_view(frame, "siam frame");
  const int ch = frame.desc.channels;
  const cv::Mat src(frame.desc.height, frame.desc.width, CV_8UC(ch), const_cast<std::uint8_t*>(frame.data), frame.stride_bytes);
  HostImage out(ImageDesc{samples, samples, ch, PixelFormat::u8});
  cv::Mat dst(samples, samples, CV_8UC(ch), out.bytes.data());
  constexpr double one = 1 << AQV_SIAM_FRAC_BITS;
  // dst (j, i) samples src at (x0 + j step_x, y0 + i step_y): the inverse map of warpAffine.
  const cv::Matx23d map(crop.step_x / one, 0, crop.x0 / one, 0, crop.step_y / one, crop.y0 / one);
  cv::warpAffine(src, dst, map, dst.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(fill[0], fill[1], fill[2]));
  return out;
}

}  // namespace aquavis
