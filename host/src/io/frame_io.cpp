#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#if AQUAVIS_HAS_VIDEOIO
#include <opencv2/videoio.hpp>
#endif
#include <set>
#include <system_error>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "image_decode.hpp"

namespace aquavis::io {
namespace fs = std::filesystem;
namespace {

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

Error io_error(const fs::path& p, const std::string& what) { return Error(ErrorKind::io, p.string() + ": " + what); }

HostImage to_host(const cv::Mat& m) {
  cv::Mat u8 = m;
  if (m.depth() != CV_8U) m.convertTo(u8, CV_8U, m.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  cv::Mat bgr = u8;
  if (u8.channels() == 4) cv::cvtColor(u8, bgr, cv::COLOR_BGRA2BGR);
  HostImage img(ImageDesc{bgr.cols, bgr.rows, bgr.channels(), PixelFormat::u8});
  for (int y = 0; y < bgr.rows; ++y)
    std::copy_n(bgr.ptr<std::uint8_t>(y), img.desc.row_bytes(), img.bytes.data() + img.desc.row_bytes() * std::size_t(y));
  return img;
}

bool is_jpeg(const fs::path& p) {
  const std::string e = lower_extension(p);
  return e == ".jpg" || e == ".jpeg" || e == ".jpe";
}

// libjpeg decodes a JPEG cut short as far as it goes and fills the rest with grey, saying so only on
// stderr: a frame that is part grey is not a frame. A whole JPEG ends with the end-of-image marker
// FF D9 (which cannot occur inside the coded data, where FF is stuffed); some cameras pad after it, so
// the last 4 KB are searched.
bool has_jpeg_end_marker(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 4096);
  std::string bytes(std::size_t(tail), '\0');
  in.seekg(size - tail);
  in.read(bytes.data(), tail);
  return in && bytes.find("\xFF\xD9") != std::string::npos;
}

HostImage read_image(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw io_error(p, "no such file");
  if (fs::file_size(p, ec) == 0) throw io_error(p, "the file is empty");
  cv::Mat m = decode_image_file(p, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw io_error(p, "cannot decode the image (unreadable, truncated or not an image)");
  if (m.cols == 0 || m.rows == 0) throw io_error(p, "zero-sized image");
  if (m.channels() == 2) throw io_error(p, "2-channel images are not supported");
  if (is_jpeg(p) && !has_jpeg_end_marker(p)) throw io_error(p, "truncated JPEG (no end-of-image marker): the file was cut short");
  return to_host(m);
}

void check_same_size(const HostImage& img, const std::optional<ImageDesc>& first, const std::string& what) {
  if (first && !(img.desc == *first))
    throw Error(ErrorKind::invalid_argument, what + ": image is " + to_string(img.desc) +
                                                 " but the first image of the input is " + to_string(*first) +
                                                 " (all frames of an input must have one size)");
}

#if AQUAVIS_HAS_VIDEOIO  // the frames of videos, cameras and streams
std::string frame_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d", index + 1);
  return name;
}
#endif

class ListSource final : public FrameSource {
 public:
  ListSource(std::vector<fs::path> files, MediaKind k, const SourceOptions& o) : files_(std::move(files)), kind_(k), options_(o) {}
  MediaKind kind() const override { return kind_; }
  std::optional<int> frame_count() const override { return int(files_.size()); }
  double fps() const override { return 0; }
  std::optional<Frame> next() override {
    if (pos_ >= files_.size()) return std::nullopt;
    const std::size_t index = pos_++;  // advance first: a caller may skip a corrupt frame and go on
    const fs::path& p = files_[index];
    const double t = options_.sequence_fps > 0 ? double(index) / options_.sequence_fps : double(index);
    Frame f{read_image(p), p.filename().string(), int(index), t};
    if (!options_.allow_size_change) check_same_size(f.image, first_, p.string());
    if (!first_) first_ = f.image.desc;
    return f;
  }

 private:
  std::vector<fs::path> files_;
  MediaKind kind_;
  SourceOptions options_;
  std::size_t pos_ = 0;
  std::optional<ImageDesc> first_;
};

#if AQUAVIS_HAS_VIDEOIO
// Videos, cameras and streams: everything OpenCV's VideoCapture reads.
class CaptureSource final : public FrameSource {
 public:
  // Opens the capture again after a drop (cameras and streams); throws Error(io) when it cannot.
  using Reopen = std::function<std::unique_ptr<cv::VideoCapture>()>;

  CaptureSource(std::string name, MediaKind kind, std::unique_ptr<cv::VideoCapture> cap, const SourceOptions& o, Reopen reopen = {})
      : name_(std::move(name)), kind_(kind), cap_(std::move(cap)), options_(o), reopen_(std::move(reopen)) {
    const double n = cap_->get(cv::CAP_PROP_FRAME_COUNT);
    if (kind_ != MediaKind::camera && n > 0 && n < 1e9) count_ = int(n);
    const double fps = cap_->get(cv::CAP_PROP_FPS);
    fps_ = std::isfinite(fps) && fps > 0 && fps < 1e4 ? fps : 0;
    time_base_ = kind_ == MediaKind::camera ? TimeBase::clock : TimeBase::stream;
  }
  MediaKind kind() const override { return kind_; }
  std::optional<int> frame_count() const override { return count_; }
  double fps() const override { return fps_; }
  TimeBase time_base() const override { return time_base_; }
  int reconnects() const override { return reconnects_; }
  std::optional<Frame> next() override {
    if (ended_) return std::nullopt;
    cv::Mat m;
    while (!read(m))
      if (finished() || !reconnect()) return end_of_input();
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
    last_clock_ = now;
    Frame f{to_host(m), frame_name(index_), index_, timestamp(now)};
    if (!options_.allow_size_change) check_same_size(f.image, first_, name_ + " frame " + std::to_string(index_ + 1));
    if (!first_) first_ = f.image.desc;
    ++index_;
    return f;
  }

 private:
  std::string what_it_is() const { return kind_ == MediaKind::camera ? "camera" : kind_ == MediaKind::stream ? "stream" : "video"; }

  // A finite stream that delivered all its frames (on this connection) ended; it did not drop.
  bool finished() const { return kind_ == MediaKind::stream && count_ && index_ - connection_start_ + 1 >= *count_; }

  bool read(cv::Mat& m) {
    try {
      return cap_->read(m) && !m.empty();
    } catch (const cv::Exception& e) {
      failure_ = e.what();
      return false;
    }
  }

  // After a drop of a camera or stream that has delivered frames: opens it again, up to
  // reconnect_attempts times, reconnect_delay apart. The new connection's timestamps start at 0, so t
  // goes on from the clock time of the gap.
  bool reconnect() {
    if (!reopen_ || index_ == 0 || options_.reconnect_attempts <= 0) return false;
    for (int attempt = 1; attempt <= options_.reconnect_attempts; ++attempt) {
      spdlog::warn("{}: the {} stopped after {} frames; reconnecting ({} of {}) in {} ms", name_, what_it_is(), index_, attempt,
                   options_.reconnect_attempts, options_.reconnect_delay.count());
      std::this_thread::sleep_for(options_.reconnect_delay);
      try {
        cap_ = reopen_();
      } catch (const Error& e) {
        failure_ = e.what();
        continue;
      }
      ++reconnects_;
      connection_start_ = index_;
      const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count();
      if (time_base_ == TimeBase::stream) {
        t_offset_ += now - last_clock_ + (last_ms_ - first_ms_) / 1000.0;
        fresh_connection_ = true;
      }
      spdlog::warn("{}: reconnected; going on from frame {}", name_, index_ + 1);
      return true;
    }
    return false;
  }

  std::optional<Frame> end_of_input() {
    ended_ = true;
    const std::string what = what_it_is();
    if (index_ == 0) throw io_error(name_, "the " + what + " gave no decodable frame" + reason());
    if (kind_ == MediaKind::video && !(count_ && index_ + 1 < *count_)) return std::nullopt;  // the end of the file
    if (finished()) return std::nullopt;
    if (count_)
      throw InputLost(name_ + ": the " + what + " ended after " + std::to_string(index_) + " of its " + std::to_string(*count_) +
                      " frames (truncated or corrupt)" + reason());
    throw InputLost(name_ + ": the " + what + " stopped delivering frames after " + std::to_string(index_) +
                    " frames (disconnected, or no frame within the read timeout)" + reason());
  }
  std::string reason() const { return failure_.empty() ? "" : ": " + failure_; }

  // Container timestamps while they are usable (finite and increasing), else index / fps for good.
  double timestamp(double clock_seconds) {
    if (time_base_ == TimeBase::clock) return clock_seconds;
    if (time_base_ == TimeBase::stream) {
      const double ms = cap_->get(cv::CAP_PROP_POS_MSEC);
      if (std::isfinite(ms) && ms >= 0 && (index_ == 0 || fresh_connection_ || ms > last_ms_)) {
        if (index_ == 0 || fresh_connection_) first_ms_ = ms;
        fresh_connection_ = false;
        last_ms_ = ms;
        return t_offset_ + (ms - first_ms_) / 1000.0;
      }
      time_base_ = TimeBase::frame_rate;
    }
    return fps_ > 0 ? index_ / fps_ : double(index_);
  }

  std::string name_;
  MediaKind kind_;
  std::unique_ptr<cv::VideoCapture> cap_;
  SourceOptions options_;
  std::optional<int> count_;
  double fps_ = 0;
  TimeBase time_base_ = TimeBase::stream;
  double first_ms_ = 0, last_ms_ = 0;
  int index_ = 0;
  bool ended_ = false;
  std::string failure_;
  std::optional<ImageDesc> first_;
  std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
  Reopen reopen_;
  int reconnects_ = 0;
  int connection_start_ = 0;  // index of the first frame of the current connection
  double last_clock_ = 0;  // clock time (s since open) of the last frame read
  double t_offset_ = 0;    // t of the current connection's first timestamp
  bool fresh_connection_ = false;
};
#endif

bool is_url(const std::string& s) {
  const auto colon = s.find("://");
  if (colon == std::string::npos || colon == 0) return false;
  return std::all_of(s.begin(), s.begin() + std::ptrdiff_t(colon), [](unsigned char c) { return std::isalnum(c) || c == '+' || c == '-' || c == '.'; }) &&
         std::isalpha(static_cast<unsigned char>(s[0]));
}

bool is_camera_index(const std::string& s) {
  return !s.empty() && s.size() <= 3 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

#if AQUAVIS_HAS_VIDEOIO
void set_low_latency(cv::VideoCapture& cap) {
  // One frame of driver buffering: a pipeline slower than the camera gets the newest frame, not an old one.
  // (V4L2 honours it; FFmpeg ignores it and buffers by its own options.)
  cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
}

std::unique_ptr<cv::VideoCapture> open_camera_capture(const std::string& input) {
  auto cap = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  try {
    opened = is_camera_index(input) ? cap->open(std::stoi(input), cv::CAP_V4L2) : cap->open(input, cv::CAP_V4L2);
  } catch (const cv::Exception& e) {
    throw io_error(input, std::string("cannot open the camera: ") + e.what());
  }
  if (!opened || !cap->isOpened()) throw io_error(input, "cannot open the camera (busy, not a capture device, or no permission?)");
  set_low_latency(*cap);
  return cap;
}

std::unique_ptr<FrameSource> open_camera(const std::string& input, const SourceOptions& o) {
  return std::make_unique<CaptureSource>(input, MediaKind::camera, open_camera_capture(input), o,
                                         [input] { return open_camera_capture(input); });
}

std::unique_ptr<cv::VideoCapture> open_stream_capture(const std::string& url, const SourceOptions& o) {
  // OpenCV reads OPENCV_FFMPEG_CAPTURE_OPTIONS at each open; the user's own setting wins.
  const char* env = "OPENCV_FFMPEG_CAPTURE_OPTIONS";
  const bool set_here = std::getenv(env) == nullptr;
  if (set_here) ::setenv(env, "rtsp_transport;tcp|fflags;nobuffer", 0);
  auto cap = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  std::string why;
  try {
    opened = cap->open(url, cv::CAP_FFMPEG,
                       {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, int(o.open_timeout.count()), cv::CAP_PROP_READ_TIMEOUT_MSEC,
                        int(o.read_timeout.count())});
  } catch (const cv::Exception& e) {
    why = std::string(": ") + e.what();
  }
  if (set_here) ::unsetenv(env);
  if (!opened || !cap->isOpened())
    throw io_error(url, "cannot open the stream within " + std::to_string(o.open_timeout.count()) +
                            " ms (unreachable, refused, or not a video stream)" + why);
  set_low_latency(*cap);
  return cap;
}

std::unique_ptr<FrameSource> open_stream(const std::string& url, const SourceOptions& o) {
  return std::make_unique<CaptureSource>(url, MediaKind::stream, open_stream_capture(url, o), o,
                                         [url, o] { return open_stream_capture(url, o); });
}

std::unique_ptr<FrameSource> open_video(const fs::path& p, const SourceOptions& o) {
  auto cap = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  // FFmpeg, else GStreamer, by name: with no backend named OpenCV also tries libgphoto2, which scans the
  // USB buses for cameras (seconds, and a leak LeakSanitizer reports) before it gives up on a file.
  for (const int backend : {int(cv::CAP_FFMPEG), int(cv::CAP_GSTREAMER)}) {
    try {
      opened = cap->open(p.string(), backend) && cap->isOpened();
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (opened) break;
  }
  if (!opened) throw io_error(p, "cannot open the video (unsupported or corrupt)");
  return std::make_unique<CaptureSource>(p.string(), MediaKind::video, std::move(cap), o);
}

#else
// Built without OpenCV videoio (AQUAVIS_WITH_VIDEOIO=OFF): images and folders only.
Error no_videoio(const std::string& input, const char* what) {
  return io_error(input, std::string("cannot open the ") + what +
                             ": aquavis was built without OpenCV videoio (AQUAVIS_WITH_VIDEOIO=OFF); images and folders of "
                             "images still work");
}
std::unique_ptr<FrameSource> open_camera(const std::string& input, const SourceOptions&) { throw no_videoio(input, "camera"); }
std::unique_ptr<FrameSource> open_stream(const std::string& url, const SourceOptions&) { throw no_videoio(url, "stream"); }
std::unique_ptr<FrameSource> open_video(const fs::path& p, const SourceOptions&) { throw no_videoio(p.string(), "video"); }
#endif

cv::Mat as_mat(const HostImage& img) {
  return cv::Mat(img.desc.height, img.desc.width, CV_8UC(img.desc.channels), const_cast<std::uint8_t*>(img.bytes.data()));
}

// Writes name.tmp<ext> and renames it into place: a failed write leaves no partial file.
void write_image_atomically(const fs::path& target, const HostImage& img) {
  fs::path tmp = target;
  std::string name(".");
  name.append(target.stem().string()).append(".partial").append(target.extension().string());
  tmp.replace_filename(name);
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), as_mat(img));
  } catch (const cv::Exception& e) {
    std::error_code ignored;
    fs::remove(tmp, ignored);  // an encoder that failed halfway leaves no hidden temporary
    throw io_error(target, std::string("cannot write the image: ") + e.what());
  }
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw io_error(target, "cannot write the image (is the folder writable and the extension an image format?)");
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw io_error(target, "cannot move the written image into place: " + ec.message());
  }
}

class ImageSink final : public FrameSink {
 public:
  explicit ImageSink(fs::path p) : path_(std::move(p)) {}
  void write(const Frame& f) override {
    if (written_ > 0) throw io_error(path_, "an image output takes exactly one frame");
    write_image_atomically(path_, f.image);
    ++written_;
  }
  void close() override {}
  int frames_written() const override { return written_; }

 private:
  fs::path path_;
  int written_ = 0;
};

class FolderSink final : public FrameSink {
 public:
  explicit FolderSink(fs::path p) : dir_(std::move(p)) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec || !fs::is_directory(dir_)) throw io_error(dir_, "cannot create the output folder" + (ec ? ": " + ec.message() : ""));
  }
  void write(const Frame& f) override {
    fs::path name = f.name;
    if (!is_image_file(name)) name += ".png";
    write_image_atomically(dir_ / name, f.image);
    ++written_;
  }
  void close() override {}
  int frames_written() const override { return written_; }

 private:
  fs::path dir_;
  int written_ = 0;
};

#if AQUAVIS_HAS_VIDEOIO
class VideoSink final : public FrameSink {
 public:
  VideoSink(fs::path p, double fps) : path_(std::move(p)), fps_(fps > 0 ? fps : 15.0) {}
  ~VideoSink() override { close(); }
  void write(const Frame& f) override {
    if (!writer_.isOpened()) {
      const int fourcc = lower_extension(path_) == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                                          : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      if (!writer_.open(path_.string(), fourcc, fps_, cv::Size(f.image.desc.width, f.image.desc.height),
                        f.image.desc.channels == 3))
        throw io_error(path_, "cannot open the output video for writing");
    }
    writer_.write(as_mat(f.image));
    ++written_;
  }
  void close() override {
    if (writer_.isOpened()) writer_.release();
  }
  int frames_written() const override { return written_; }

 private:
  fs::path path_;
  double fps_;
  cv::VideoWriter writer_;
  int written_ = 0;
};

#else
class VideoSink final : public FrameSink {
 public:
  VideoSink(const fs::path& p, double) { throw no_videoio(p.string(), "output video"); }
  void write(const Frame&) override {}
  void close() override {}
  int frames_written() const override { return 0; }
};
#endif

}  // namespace

HostImage read_mask(const fs::path& p) {
  const HostImage img = read_image(p);
  HostImage mask(ImageDesc{img.desc.width, img.desc.height, 1, PixelFormat::u8});
  const int c = img.desc.channels;
  for (std::size_t i = 0; i < mask.bytes.size(); ++i) {
    bool on = false;
    for (int k = 0; k < c; ++k) on = on || img.bytes[i * std::size_t(c) + std::size_t(k)] != 0;
    mask.bytes[i] = on ? 255 : 0;
  }
  return mask;
}

bool is_image_file(const fs::path& p) {
  static const std::set<std::string> exts{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm", ".pnm", ".webp"};
  return exts.count(lower_extension(p)) > 0;
}

bool is_video_file(const fs::path& p) {
  static const std::set<std::string> exts{".avi", ".mp4", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg"};
  return exts.count(lower_extension(p)) > 0;
}

std::string_view to_string(MediaKind kind) {
  switch (kind) {
    case MediaKind::image: return "image";
    case MediaKind::folder: return "image sequence";
    case MediaKind::video: return "video file";
    case MediaKind::camera: return "camera";
    case MediaKind::stream: return "network stream";
  }
  return "?";
}

std::string_view to_string(TimeBase base) {
  switch (base) {
    case TimeBase::stream: return "the stream's timestamps";
    case TimeBase::frame_rate: return "frame index / frame rate";
    case TimeBase::clock: return "a monotonic clock since the camera opened";
  }
  return "?";
}

std::unique_ptr<FrameSource> open_source(const fs::path& input, const SourceOptions& options) {
  std::error_code ec;
  const std::string text = input.string();
  if (is_url(text)) return open_stream(text, options);
  if (text.rfind("/dev/video", 0) == 0) {
    if (!fs::exists(input, ec)) throw io_error(input, "no such camera device (is it connected? see ls /dev/video*)");
    return open_camera(text, options);
  }
  if (is_camera_index(text) && !fs::exists(input, ec)) {
    if (!fs::exists("/dev/video" + text, ec)) throw io_error(input, "no camera with index " + text + " (no /dev/video" + text + ")");
    return open_camera(text, options);
  }
  if (!fs::exists(input, ec)) throw io_error(input, "no such file or folder");
  if (fs::is_directory(input, ec)) {
    // A CDnet sequence keeps its frames in input/, an OTB or VOT sequence in img/.
    for (const char* sub : {"input", "img"})
      if (fs::is_directory(input / sub, ec)) return open_source(input / sub, options);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input, ec))
      if (e.is_regular_file() && is_image_file(e.path())) files.push_back(e.path());
    if (ec) throw io_error(input, "cannot list the folder: " + ec.message());
    if (files.empty()) throw io_error(input, "the folder holds no images (.png, .jpg, .bmp, .tif, ...)");
    std::sort(files.begin(), files.end());
    return std::make_unique<ListSource>(std::move(files), MediaKind::folder, options);
  }
  if (is_video_file(input)) return open_video(input, options);
  return std::make_unique<ListSource>(std::vector<fs::path>{input}, MediaKind::image, options);
}

std::unique_ptr<FrameSink> open_sink(const fs::path& output, MediaKind kind, double fps) {
  std::error_code ec;
  const fs::path parent = output.has_parent_path() ? output.parent_path() : fs::path(".");
  switch (kind) {
    case MediaKind::image:
      if (!is_image_file(output)) throw io_error(output, "an image input needs an image output (.png, .jpg, ...)");
      if (!fs::is_directory(parent, ec)) throw io_error(output, "the output folder " + parent.string() + " does not exist");
      return std::make_unique<ImageSink>(output);
    case MediaKind::folder:
      if (fs::exists(output, ec) && !fs::is_directory(output, ec)) throw io_error(output, "a folder input needs a folder output, and this is a file");
      return std::make_unique<FolderSink>(output);
    case MediaKind::video:
    case MediaKind::camera:
    case MediaKind::stream:
      if (!is_video_file(output)) throw io_error(output, "a video input needs a video output (.avi, .mp4, ...)");
      if (!fs::is_directory(parent, ec)) throw io_error(output, "the output folder " + parent.string() + " does not exist");
      return std::make_unique<VideoSink>(output, fps);
  }
  throw io_error(output, "unknown output kind");
}

}  // namespace aquavis::io
