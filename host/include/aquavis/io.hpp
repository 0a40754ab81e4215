// Frames in and out of files: single images, folders of images, videos (through OpenCV).
// Every failure is an aquavis::Error(io or invalid_argument) that names the path and what is wrong.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "aquavis/image.hpp"

namespace aquavis::io {

enum class MediaKind { image, folder, video };

struct Frame {
  HostImage image;   // 8-bit, 1 or 3 channels (B,G,R)
  std::string name;  // file name for folder/image inputs, "frame_000001" for videos
  int index = 0;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual MediaKind kind() const = 0;
  // Total frames when known (images, folders, most video files), else nullopt.
  virtual std::optional<int> frame_count() const = 0;
  virtual double fps() const = 0;  // video frame rate; 0 for images and folders
  // The next frame, or nullopt at the end. Throws for an undecodable file or a frame whose size differs
  // from the first one's.
  virtual std::optional<Frame> next() = 0;
};

// INPUT is an image file, a folder holding images (sorted by name; other files ignored), a sequence folder
// with its frames in input/ (CDnet) or img/ (OTB, VOT), or a video. A frame that cannot be decoded throws
// from next(); the source has moved past it, so a caller may warn and go on.
std::unique_ptr<FrameSource> open_source(const std::filesystem::path& input);

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void write(const Frame& frame) = 0;
  // Finishes the output (closes the video). Safe to call twice.
  virtual void close() = 0;
  virtual int frames_written() const = 0;
};

// OUTPUT of the same kind as the input: an image file, a folder (created; file names kept), a video.
// Images are written to a temporary name and renamed, so a failed write never leaves a partial file.
std::unique_ptr<FrameSink> open_sink(const std::filesystem::path& output, MediaKind kind, double fps);

// A mask image (a region of interest): one channel, nonzero -> 255. Throws Error(io) naming the file.
HostImage read_mask(const std::filesystem::path& path);

bool is_image_file(const std::filesystem::path& path);
bool is_video_file(const std::filesystem::path& path);

}  // namespace aquavis::io
