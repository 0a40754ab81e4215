// cv::imread with aquavis's errors, for every reader of image files in aquavis::io (frames, masks, CDnet
// ROIs, Middlebury scenes). OpenCV throws its own cv::Exception for some files (a header declaring more
// pixels than its limit, a decoder's assertion); those become Error(io) naming the file.
#pragma once
#include <filesystem>
#include <opencv2/core.hpp>

namespace aquavis::io {

// cv::imread(file, flags): empty when OpenCV cannot decode the file or it is not PNG, JPEG, BMP, TIFF,
// PBM/PGM/PPM or WebP by its first bytes (the caller says what it expected).
// Throws Error(io) "FILE: the image is too large to decode: its header declares WxH ..." naming OpenCV's
// limits, or "FILE: cannot decode the image: ..." for any other OpenCV failure.
cv::Mat decode_image_file(const std::filesystem::path& file, int flags);

}  // namespace aquavis::io
