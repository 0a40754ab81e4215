#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>
#include <system_error>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"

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

HostImage read_image(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw io_error(p, "no such file");
  if (fs::file_size(p, ec) == 0) throw io_error(p, "the file is empty");
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw io_error(p, "cannot decode the image (unreadable, truncated or not an image)");
  if (m.cols == 0 || m.rows == 0) throw io_error(p, "zero-sized image");
  if (m.channels() == 2) throw io_error(p, "2-channel images are not supported");
  return to_host(m);
}

void check_same_size(const HostImage& img, const std::optional<ImageDesc>& first, const fs::path& p) {
  if (first && !(img.desc == *first))
    throw Error(ErrorKind::invalid_argument, p.string() + ": image is " + to_string(img.desc) +
                                                 " but the first image of the input is " + to_string(*first) +
                                                 " (all frames of an input must have one size)");
}

class ListSource final : public FrameSource {
 public:
  ListSource(std::vector<fs::path> files, MediaKind k) : files_(std::move(files)), kind_(k) {}
  MediaKind kind() const override { return kind_; }
  std::optional<int> frame_count() const override { return int(files_.size()); }
  double fps() const override { return 0; }
  std::optional<Frame> next() override {
    if (pos_ >= files_.size()) return std::nullopt;
    const std::size_t index = pos_++;  // advance first: a caller may skip a corrupt frame and go on
    const fs::path& p = files_[index];
    Frame f{read_image(p), p.filename().string(), int(index)};
    check_same_size(f.image, first_, p);
    if (!first_) first_ = f.image.desc;
    return f;
  }

 private:
  std::vector<fs::path> files_;
  MediaKind kind_;
  std::size_t pos_ = 0;
  std::optional<ImageDesc> first_;
};

class VideoSource final : public FrameSource {
 public:
  explicit VideoSource(const fs::path& p) : path_(p) {
    if (!cap_.open(p.string())) throw io_error(p, "cannot open the video (unsupported or corrupt)");
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    if (n > 0) count_ = int(n);
    fps_ = cap_.get(cv::CAP_PROP_FPS);
  }
  MediaKind kind() const override { return MediaKind::video; }
  std::optional<int> frame_count() const override { return count_; }
  double fps() const override { return fps_; }
  std::optional<Frame> next() override {
    cv::Mat m;
    if (!cap_.read(m) || m.empty()) {
      if (index_ == 0) throw io_error(path_, "the video holds no decodable frame");
      return std::nullopt;
    }
    Frame f{to_host(m), "frame_" + std::to_string(index_ + 1), index_};
    check_same_size(f.image, first_, path_);
    if (!first_) first_ = f.image.desc;
    ++index_;
    return f;
  }

 private:
  fs::path path_;
  cv::VideoCapture cap_;
  std::optional<int> count_;
  double fps_ = 0;
  int index_ = 0;
  std::optional<ImageDesc> first_;
};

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

std::unique_ptr<FrameSource> open_source(const fs::path& input) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw io_error(input, "no such file or folder");
  if (fs::is_directory(input, ec)) {
    // A CDnet sequence keeps its frames in input/, an OTB or VOT sequence in img/.
    for (const char* sub : {"input", "img"})
      if (fs::is_directory(input / sub, ec)) return open_source(input / sub);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input, ec))
      if (e.is_regular_file() && is_image_file(e.path())) files.push_back(e.path());
    if (ec) throw io_error(input, "cannot list the folder: " + ec.message());
    if (files.empty()) throw io_error(input, "the folder holds no images (.png, .jpg, .bmp, .tif, ...)");
    std::sort(files.begin(), files.end());
    return std::make_unique<ListSource>(std::move(files), MediaKind::folder);
  }
  if (is_video_file(input)) return std::make_unique<VideoSource>(input);
  return std::make_unique<ListSource>(std::vector<fs::path>{input}, MediaKind::image);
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
      if (!is_video_file(output)) throw io_error(output, "a video input needs a video output (.avi, .mp4, ...)");
      if (!fs::is_directory(parent, ec)) throw io_error(output, "the output folder " + parent.string() + " does not exist");
      return std::make_unique<VideoSink>(output, fps);
  }
  throw io_error(output, "unknown output kind");
}

}  // namespace aquavis::io
