// Rig files through cv::FileStorage: OpenCV's own matrix nodes (!!opencv-matrix / <type_id>) or plain
// sequences of numbers, so that what OpenCV writes reads here and what aquavis writes reads in OpenCV.
#include "aquavis/stereo_rig.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "aquavis/config.hpp"
#include "aquavis/error.hpp"

namespace aquavis {
namespace {

// A NUL byte sends OpenCV 4.6's XML parser to a null pointer (SIGSEGV in FileStorage::Impl::open; found by
// fuzz_stereo_rig, corpus/stereo_rig/finding-xml-nul-bytes); YAML, XML and JSON text never holds one.
void refuse_nul_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (const auto at = bytes.find('\0'); at != std::string::npos)
    throw Error(ErrorKind::io, "rig file " + path + ": a NUL byte at offset " + std::to_string(at) + " (not a YAML, XML or JSON text file)");
}

// OpenCV 4.6's XML parser also dereferences a null pointer when the file ends inside a tag (`<q _i=`;
// found by fuzz_stereo_rig, corpus/stereo_rig/finding-xml-ends-inside-a-tag): an XML file must close every
// tag, comment and quoted attribute it opens.
void refuse_unclosed_xml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string t{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::size_t first = t.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || t[first] != '<') return;  // not XML
  for (std::size_t i = t.find('<', first); i != std::string::npos; i = t.find('<', i)) {
    std::size_t end = std::string::npos;
    if (t.compare(i, 4, "<!--") == 0) {
      end = t.find("-->", i + 4);
    } else {
      char quote = 0;
      for (std::size_t k = i + 1; k < t.size() && end == std::string::npos; ++k) {
        if (quote) quote = t[k] == quote ? 0 : quote;
        else if (t[k] == '"' || t[k] == '\'') quote = t[k];
        else if (t[k] == '>') end = k;
      }
    }
    if (end == std::string::npos)
      throw Error(ErrorKind::io, "rig file " + path + ": the XML tag at offset " + std::to_string(i) + " is never closed (truncated?)");
    i = end + 1;
  }
}

// The open files of one rig and the name messages give them.
struct RigFiles {
  std::vector<cv::FileStorage> files;
  std::string name;

  explicit RigFiles(const std::vector<std::string>& paths) {
    for (const std::string& path : paths) {
      if (!name.empty()) name += " + ";
      name += path;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) throw Error(ErrorKind::io, "rig file " + path + ": no such file");
      // Before parsing: OpenCV's parser needs many times a file's size in memory.
      if (const auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxConfigFileBytes)
        throw Error(ErrorKind::io, "rig file " + path + ": " + std::to_string(size) + " bytes, over the " +
                                       std::to_string(kMaxConfigFileBytes) + "-byte (1 MiB) limit for rig files");
      refuse_nul_bytes(path);
      refuse_unclosed_xml(path);
      cv::FileStorage fs;
      try {
        fs.open(path, cv::FileStorage::READ);
      } catch (const cv::Exception& e) {
        throw Error(ErrorKind::io, "rig file " + path + ": not a YAML or XML file OpenCV can read (" + e.err + ")");
      } catch (const std::exception& e) {
        // OpenCV 4.6's YAML parser lets std::length_error out on an empty key (found by fuzz_stereo_rig,
        // corpus/stereo_rig/finding-yaml-length-error).
        throw Error(ErrorKind::io, "rig file " + path + ": not a YAML or XML file OpenCV can read (" + e.what() + ")");
      }
      if (!fs.isOpened()) throw Error(ErrorKind::io, "rig file " + path + ": cannot be opened as YAML or XML");
      // fs[key] asserts (cv::Exception) on a root that is not a map: a file holding one scalar or a list.
      if (const cv::FileNode root = fs.root(); !root.isMap() && !root.isNone())
        throw Error(ErrorKind::io, "rig file " + path + ": not a map of keys (M1 D1 M2 D2 R T ...)");
      files.push_back(std::move(fs));
    }
  }

  cv::FileNode find(const char* key) const {
    for (const cv::FileStorage& fs : files) {
      if (!fs.root().isMap()) continue;  // an empty file
      cv::FileNode node = fs[key];
      if (!node.empty() && !node.isNone()) return node;
    }
    return {};
  }

  [[noreturn]] void bad(const std::string& key, const std::string& what) const {
    throw Error(ErrorKind::invalid_argument, "rig file " + name + ": key " + key + " " + what);
  }

  // The numbers of a matrix node or a sequence, row-major; nullopt when the key is absent.
  std::optional<std::vector<double>> numbers(const char* key) const {
    const cv::FileNode node = find(key);
    if (node.empty()) return std::nullopt;
    std::vector<double> out;
    try {
      if (node.isSeq()) {
        for (const cv::FileNode& item : node) {
          if (!item.isReal() && !item.isInt()) bad(key, "holds something that is not a number");
          out.push_back(double(item));
        }
      } else if (node.isReal() || node.isInt()) {
        out.push_back(double(node));
      } else {
        // The declared size first: OpenCV allocates rows x cols before reading the data, so "rows: </rows3"
        // made it ask for 48 GB (found by fuzz_stereo_rig, corpus/stereo_rig/finding-matrix-rows-not-a-number).
        const cv::FileNode rows = node.isMap() ? node["rows"] : cv::FileNode(), cols = node.isMap() ? node["cols"] : cv::FileNode();
        if (!rows.isInt() || !cols.isInt()) bad(key, "is not a matrix of numbers (no integer rows and cols)");
        if (int(rows) < 0 || int(cols) < 0 || std::int64_t(int(rows)) * int(cols) > 16)
          bad(key, "declares a " + std::to_string(int(rows)) + "x" + std::to_string(int(cols)) + " matrix (a rig's have at most 16 values)");
        cv::Mat m;
        node >> m;
        if (m.empty() || m.channels() != 1) bad(key, "is not a matrix of numbers");
        cv::Mat d;
        m.convertTo(d, CV_64F);
        d = d.reshape(1, 1);
        out.assign(d.begin<double>(), d.end<double>());
      }
    } catch (const cv::Exception& e) {
      bad(key, "cannot be read as a matrix (" + e.err + ")");
    }
    for (double v : out)
      if (!std::isfinite(v)) bad(key, "holds a value that is not finite");
    return out;
  }

  std::vector<double> required(const char* key, std::initializer_list<std::size_t> sizes, const char* alias = nullptr) const {
    std::optional<std::vector<double>> v = numbers(key);
    if (!v && alias) v = numbers(alias);
    if (!v) bad(key, alias ? std::string("is missing (nor is ") + alias + ")" : std::string("is missing"));
    for (std::size_t s : sizes)
      if (v->size() == s) return *v;
    std::string want;
    for (std::size_t s : sizes) want += (want.empty() ? "" : " or ") + std::to_string(s);
    bad(key, "has " + std::to_string(v->size()) + " values, expected " + want);
  }

  std::optional<double> scalar(const char* key) const {
    const auto v = numbers(key);
    if (!v) return std::nullopt;
    if (v->size() != 1) bad(key, "is not one number");
    return (*v)[0];
  }
};

template <std::size_t N>
std::array<double, N> to_array(const std::vector<double>& v) {
  std::array<double, N> a{};
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

void check_camera(const RigFiles& f, const char* key, const std::array<double, 9>& k) {
  if (!(k[0] > 0 && k[4] > 0) || k[8] != 1.0) f.bad(key, "is not a camera matrix (fx, fy > 0, last element 1)");
}

// An image side from a key's number, checked before the conversion (a double outside int's range is UB).
int side_of(const RigFiles& f, const char* key, double v) {
  if (!(v >= 0 && v <= 65535)) f.bad(key, "gives an image side of " + std::to_string(v) + " (0 to 65535)");
  return int(v);
}

StereoRig read_values(const RigFiles& f) {
  StereoRig rig;
  rig.k1 = to_array<9>(f.required("M1", {9}, "K1"));
  rig.k2 = to_array<9>(f.required("M2", {9}, "K2"));
  check_camera(f, "M1", rig.k1);
  check_camera(f, "M2", rig.k2);
  rig.d1 = f.required("D1", {4, 5, 8, 12, 14});
  rig.d2 = f.required("D2", {4, 5, 8, 12, 14});
  const std::vector<double> r = f.required("R", {9, 3});
  if (r.size() == 3) {  // a Rodrigues vector
    cv::Mat m;
    cv::Rodrigues(cv::Mat(r, true), m);
    rig.r = to_array<9>(std::vector<double>(m.begin<double>(), m.end<double>()));
  } else {
    rig.r = to_array<9>(r);
  }
  rig.t = to_array<3>(f.required("T", {3}));

  const auto w = f.scalar("image_width"), h = f.scalar("image_height");
  if (w || h) {
    if (!w || !h) f.bad(w ? "image_height" : "image_width", "is missing (image_width and image_height come together)");
    rig.width = side_of(f, "image_width", *w);
    rig.height = side_of(f, "image_height", *h);
  } else if (auto size = f.numbers("image_size") ? f.numbers("image_size") : f.numbers("imageSize")) {
    if (size->size() != 2) f.bad("image_size", "must be [width, height]");
    rig.width = side_of(f, "image_size", (*size)[0]);
    rig.height = side_of(f, "image_size", (*size)[1]);
  }
  if (rig.width < 0 || rig.height < 0 || (rig.width == 0) != (rig.height == 0) || rig.width > 65535 || rig.height > 65535)
    f.bad("image_width", "gives an image size of " + std::to_string(rig.width) + "x" + std::to_string(rig.height));
  if (const auto rms = f.scalar("rms")) rig.rms = *rms;

  const char* rectification[] = {"R1", "R2", "P1", "P2", "Q"};
  int present = 0;
  for (const char* key : rectification) present += f.numbers(key) ? 1 : 0;
  if (present == 0) {
    if (rig.width == 0)
      f.bad("R1", "is missing (with R2 P1 P2 Q), and without image_width / image_height they cannot be computed");
    rectify_rig(rig);
    return rig;
  }
  rig.r1 = to_array<9>(f.required("R1", {9}));
  rig.r2 = to_array<9>(f.required("R2", {9}));
  rig.p1 = to_array<12>(f.required("P1", {12}));
  rig.p2 = to_array<12>(f.required("P2", {12}));
  rig.q = to_array<16>(f.required("Q", {16}));
  return rig;
}

StereoRig read_files(const std::vector<std::string>& paths) {
  const RigFiles f(paths);
  try {
    return read_values(f);
  } catch (const cv::Exception& e) {  // an OpenCV assertion on values that passed the checks (stereoRectify, Rodrigues)
    throw Error(ErrorKind::invalid_argument, "rig file " + f.name + ": OpenCV cannot use its values (" + e.err + ")");
  }
}

cv::Mat mat(const double* data, int rows, int cols) { return cv::Mat(rows, cols, CV_64F, const_cast<double*>(data)).clone(); }

}  // namespace

StereoRig read_rig(const std::string& path) { return read_files({path}); }
StereoRig read_rig(const std::string& intrinsics_path, const std::string& extrinsics_path) {
  return read_files({intrinsics_path, extrinsics_path});
}

void rectify_rig(StereoRig& rig, double alpha) {
  if (rig.width < 1 || rig.height < 1)
    throw Error(ErrorKind::invalid_argument, "stereo rectification needs the rig's image size, which is unknown");
  const cv::Size size(rig.width, rig.height);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(mat(rig.k1.data(), 3, 3), cv::Mat(rig.d1, true), mat(rig.k2.data(), 3, 3), cv::Mat(rig.d2, true), size,
                    mat(rig.r.data(), 3, 3), mat(rig.t.data(), 3, 1), r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, alpha, size);
  auto copy = [](const cv::Mat& m, double* out) {
    cv::Mat d;
    m.convertTo(d, CV_64F);
    std::copy(d.begin<double>(), d.end<double>(), out);
  };
  copy(r1, rig.r1.data());
  copy(r2, rig.r2.data());
  copy(p1, rig.p1.data());
  copy(p2, rig.p2.data());
  copy(q, rig.q.data());
}

double rectified_focal(const StereoRig& rig) { return rig.p1[0]; }

double rectified_baseline(const StereoRig& rig) {
  // P2 = [f 0 cx Tx f; 0 f cy Ty f; 0 0 1 0] (CALIB_ZERO_DISPARITY): one of Tx, Ty is 0.
  const double f = rig.p2[0];
  return f != 0 ? std::hypot(rig.p2[3], rig.p2[7]) / f : 0.0;
}

void write_rig(const std::string& path, const StereoRig& rig) {
  const std::filesystem::path target(path);
  std::string ext = target.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const int format = ext == ".xml" ? cv::FileStorage::FORMAT_XML : ext == ".json" ? cv::FileStorage::FORMAT_JSON : cv::FileStorage::FORMAT_YAML;
  std::string text;
  try {
    cv::FileStorage fs("rig", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | format);
    if (format != cv::FileStorage::FORMAT_JSON)
      fs.writeComment("aquavis stereo rig (docs/calibration.md): OpenCV's stereo_calib keys, row-major, OpenCV conventions");
    fs << "aquavis_rig" << 1;
    fs << "image_width" << rig.width << "image_height" << rig.height;
    fs << "rms" << rig.rms;
    fs << "M1" << mat(rig.k1.data(), 3, 3) << "D1" << cv::Mat(rig.d1, true).reshape(1, 1);
    fs << "M2" << mat(rig.k2.data(), 3, 3) << "D2" << cv::Mat(rig.d2, true).reshape(1, 1);
    fs << "R" << mat(rig.r.data(), 3, 3) << "T" << mat(rig.t.data(), 3, 1);
    fs << "R1" << mat(rig.r1.data(), 3, 3) << "R2" << mat(rig.r2.data(), 3, 3);
    fs << "P1" << mat(rig.p1.data(), 3, 4) << "P2" << mat(rig.p2.data(), 3, 4);
    fs << "Q" << mat(rig.q.data(), 4, 4);
    text = fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw Error(ErrorKind::io, "cannot write rig file " + path + ": " + e.err);
  }
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(ErrorKind::io, "cannot write rig file " + partial);
    out << text;
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);  // no half-written temporary left behind
      throw Error(ErrorKind::io, "cannot write rig file " + partial + " (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(partial, target, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw Error(ErrorKind::io, "cannot rename " + partial + " to " + path + ": " + ec.message());
  }
}

}  // namespace aquavis
