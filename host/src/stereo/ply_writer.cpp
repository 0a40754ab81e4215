// write_ply (aquavis/point_cloud.hpp): binary little-endian PLY through a temporary file in the target's
// folder, flushed to disk and renamed over the target, so that readers see the old file or the whole new one.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/point_cloud.hpp"

namespace aquavis {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what, int error_number) {
  throw Error(ErrorKind::io, "point cloud " + path.string() + ": " + what + ": " + std::strerror(error_number));
}

// The temporary file: created exclusively, removed again unless it was renamed.
class TemporaryFile {
 public:
  explicit TemporaryFile(const fs::path& target) : target_(target) {
    static std::atomic<unsigned> counter{0};
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    // Appended piece by piece: GCC 12's -Wrestrict misfires on "." + std::string&&.
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    path_ = folder / name;
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0) fail(target_, "cannot create a temporary file in " + folder.string(), errno);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!renamed_) ::unlink(path_.c_str());
  }

  void write(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(target_, "write failed", errno);
      done += std::size_t(n);
    }
  }

  void commit() {
    if (::fsync(fd_) != 0) fail(target_, "fsync failed", errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail(target_, "close failed", errno);
    if (::rename(path_.c_str(), target_.c_str()) != 0) fail(target_, "rename from " + path_.string() + " failed", errno);
    renamed_ = true;
  }

 private:
  fs::path target_, path_;
  int fd_ = -1;
  bool renamed_ = false;
};

void put_u32_le(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
}

}  // namespace

void write_ply(const fs::path& path, std::span<const CloudPoint> points) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  // Renaming over a device (/dev/full) or a folder would replace it: refuse anything but a regular file.
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw Error(ErrorKind::io, "point cloud " + path.string() + ": exists and is not a regular file");
  TemporaryFile file(path);
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment aquavis point cloud\nelement vertex " +
                             std::to_string(points.size()) +
                             "\nproperty float x\nproperty float y\nproperty float z\n"
                             "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  std::vector<std::uint8_t> buffer(header.begin(), header.end());
  constexpr std::size_t flush_bytes = 1 << 16;
  buffer.reserve(flush_bytes + 15);
  for (const CloudPoint& p : points) {
    put_u32_le(buffer, std::bit_cast<std::uint32_t>(p.x));
    put_u32_le(buffer, std::bit_cast<std::uint32_t>(p.y));
    put_u32_le(buffer, std::bit_cast<std::uint32_t>(p.z));
    buffer.insert(buffer.end(), {p.r, p.g, p.b});
    if (buffer.size() >= flush_bytes) {
      file.write(buffer);
      buffer.clear();
    }
  }
  file.write(buffer);
  file.commit();
}

}  // namespace aquavis
