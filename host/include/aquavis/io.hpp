// Frames in and out of files, cameras and network streams: single images, folders of images, videos,
// V4L2 cameras and RTSP/HTTP/UDP streams (through OpenCV's VideoCapture and its FFmpeg back-end).
// Every failure is an aquavis::Error(io or invalid_argument) that names the input and what is wrong.
#pragma once
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/image.hpp"

namespace aquavis::io {

enum class MediaKind { image, folder, video, camera, stream };
std::string_view to_string(MediaKind kind);

struct Frame {
  HostImage image;   // 8-bit, 1 or 3 channels (B,G,R)
  std::string name;  // file name for folder/image inputs, "frame_000001" (1-based) for videos, cameras, streams
  int index = 0;     // 0-based, counting the frames the source delivered (a skipped corrupt file counts)
  double t = 0;      // capture time in seconds; how a source measures it is its TimeBase
};

// Where Frame::t comes from.
enum class TimeBase {
  stream,     // the container's or stream's timestamps (CAP_PROP_POS_MSEC), from 0 at the first frame
  frame_rate, // frame index / frame rate: no usable timestamps (image sequences, some videos)
  clock,      // a monotonic clock started when the source was opened (live cameras)
};
std::string_view to_string(TimeBase base);

// Thrown by next() when an input stops before its end: a camera or stream that fails or stops
// delivering, a video that ends more than one frame before the length its header declares. Every frame
// before it was delivered intact.
class InputLost : public Error {
 public:
  explicit InputLost(const std::string& message) : Error(ErrorKind::io, message) {}
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual MediaKind kind() const = 0;
  // Total frames when known (images, folders, most video files), else nullopt.
  virtual std::optional<int> frame_count() const = 0;
  virtual double fps() const = 0;  // video or camera frame rate as reported; 0 for images and folders
  // The next frame, or nullopt at the end. Throws Error(io) for an undecodable file, InputLost for an
  // input that stops early, Error(invalid_argument) for a frame whose size differs from the first one's
  // (unless SourceOptions::allow_size_change).
  virtual std::optional<Frame> next() = 0;
  // Where Frame::t comes from (a video may start with TimeBase::stream and fall back to frame_rate).
  virtual TimeBase time_base() const { return TimeBase::frame_rate; }
  // Times a dropped camera or stream was opened again (SourceOptions::reconnect_attempts).
  virtual int reconnects() const { return 0; }
};

struct SourceOptions {
  // Image sequences have no clock: Frame::t = index / sequence_fps; 0: t = index.
  double sequence_fps = 0;
  // Network streams (FFmpeg): give up opening, or waiting for a frame, after this long.
  std::chrono::milliseconds open_timeout{10000}, read_timeout{10000};
  // false: a frame whose size differs from the first one's throws; true: it is delivered (the caller
  // adapts, e.g. restarts its pipeline).
  bool allow_size_change = false;
  // Cameras and network streams that stop delivering frames are opened again, up to this many times in
  // a row, reconnect_delay apart, before next() throws InputLost; a frame read resets the count. Frame
  // indices go on counting, and t goes on from the wall-clock time of the gap (a new connection's
  // timestamps start again at 0). 0: the first drop is final.
  int reconnect_attempts = 0;
  std::chrono::milliseconds reconnect_delay{1000};
};

// INPUT is
//  - an image file, a folder holding images (sorted by name; other files ignored), a sequence folder
//    with its frames in input/ (CDnet) or img/ (OTB, VOT): t = index / sequence_fps;
//  - a video file (.avi .mp4 .mkv ...): t from the container's timestamps while they increase, else
//    index / fps;
//  - a V4L2 camera, /dev/videoN or a bare index N (when no file of that name exists): t from a monotonic
//    clock since open; the capture buffer is set to 1 frame (CAP_PROP_BUFFERSIZE) so frames are fresh;
//  - a network stream, SCHEME://... (rtsp, http, https, udp, tcp, rtmp, ...), through FFmpeg with the
//    open and read timeouts of `options` and, unless OPENCV_FFMPEG_CAPTURE_OPTIONS is set,
//    "rtsp_transport;tcp|fflags;nobuffer" (TCP: no smeared frames from lost UDP packets; nobuffer: no
//    demuxer read-ahead, the lowest latency): t from the stream's timestamps.
// A frame file that cannot be decoded throws from next(); the source has moved past it, so a caller may
// warn and go on. A camera or stream that cannot be opened throws Error(io) naming it.
std::unique_ptr<FrameSource> open_source(const std::filesystem::path& input, const SourceOptions& options = {});

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void write(const Frame& frame) = 0;
  // Finishes the output (closes the video). Safe to call twice.
  virtual void close() = 0;
  virtual int frames_written() const = 0;
};

// OUTPUT of the same kind as the input: an image file, a folder (created; file names kept), a video
// (also for camera and stream inputs).
// Images are written to a temporary name and renamed, so a failed write never leaves a partial file.
std::unique_ptr<FrameSink> open_sink(const std::filesystem::path& output, MediaKind kind, double fps);

// A mask image (a region of interest): one channel, nonzero -> 255. Throws Error(io) naming the file.
HostImage read_mask(const std::filesystem::path& path);

bool is_image_file(const std::filesystem::path& path);
bool is_video_file(const std::filesystem::path& path);

}  // namespace aquavis::io
