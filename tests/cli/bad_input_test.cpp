// The bad-input table (docs/reliability.md, "Bad input"): each row feeds one command one bad input or
// one unwritable output, made here in a scratch folder, and checks the documented exit code, a message
// naming the problem, no crash (a signal would show as 128 + N), and that what was written before the
// problem stays valid: JSON lines whole, images complete, no hidden temporary (.partial) left behind.
// A second test stops commands with SIGINT/SIGTERM mid-run.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <regex>
#include <string>
#include <vector>
#if AQUAVIS_HAS_VIDEOIO
#include <opencv2/videoio.hpp>
#endif

namespace fs = std::filesystem;

namespace {

#if AQUAVIS_HAS_DNN
constexpr int kMissingBackboneCode = 3;
constexpr const char* kMissingBackboneMessage = "/nonexistent\\.onnx: no such file";
constexpr const char* kBrokenBackboneMessage = "bad\\.onnx is not an ONNX model";
#else  // built without OpenCV dnn: any backbone is refused at start-up, naming the build option
constexpr int kMissingBackboneCode = 2;
constexpr const char* kMissingBackboneMessage = "built without OpenCV dnn";
constexpr const char* kBrokenBackboneMessage = "built without OpenCV dnn";
#endif

struct Outcome {
  int code = -1;
  std::string output;  // stderr, and stdout unless the command line redirects it
};

// A shell command line; it may redirect stdout (> /dev/full), its stderr always comes back.
Outcome run_shell(const std::string& command_line) {
  const std::string cmd = "(" + command_line + ") 2>&1";
  Outcome r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), int(buf.size()), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// `limits`: shell commands run first in the child's shell (ulimit -v); `prefix`: a command the child
// runs under (setpriv).
Outcome run_aquavis(const std::string& args, const std::string& limits = {}, const std::string& prefix = {}) {
  return run_shell((limits.empty() ? "" : limits + " && ") + "exec " + prefix + AQUAVIS_EXE + " " + args);
}

// --- input makers ---------------------------------------------------------------------------------

cv::Mat textured(int w, int h, int shift = 0, int type = CV_8UC3) {
  cv::Mat m(h, w, type);
  cv::randu(m, cv::Scalar::all(60), cv::Scalar::all(120));
  const cv::Rect square(std::min(w - 12, 4 + 2 * shift), h / 3, 12, 12);
  for (int y = 0; y < square.height; ++y)
    for (int x = 0; x < square.width; ++x) {
      const bool white = (x / 3 + y / 3) % 2 != 0;
      if (m.channels() == 3) m.at<cv::Vec3b>(square.y + y, square.x + x) = white ? cv::Vec3b(250, 250, 250) : cv::Vec3b(5, 5, 5);
    }
  return m;
}

void write_image(const fs::path& p, const cv::Mat& m) {
  fs::create_directories(p.parent_path());
  ASSERT_TRUE(cv::imwrite(p.string(), m)) << p;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

void cut_to_a_third(const fs::path& p) { write_bytes(p, read_bytes(p).substr(0, read_bytes(p).size() / 3)); }

std::string random_bytes(std::size_t n) {
  std::mt19937 random(18);
  std::string s(n, '\0');
  for (char& c : s) c = char(random() & 0xff);
  return s;
}

// An OTB-style sequence of `frames` 64x48 frames (img/0001.png, ...) and `rows` ground-truth rows.
fs::path sequence(const fs::path& root, int frames, int rows = -1) {
  for (int t = 1; t <= frames; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "img/%04d.png", t);
    write_image(root / name, textured(64, 48, t));
  }
  std::ofstream gt(root / "groundtruth_rect.txt");
  for (int t = 1; t <= (rows < 0 ? frames : rows); ++t) gt << std::min(64 - 12, 4 + 2 * t) + 1 << "," << 48 / 3 + 1 << ",12,12\n";
  return root;
}

// A grey PNG whose header says 20000 x 20000 and whose pixels (all 0) follow, deflated to ~0.4 MB.
void write_huge_png(const fs::path& p) {
  constexpr std::uint32_t side = 20000;
  auto be32 = [](std::string& s, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) s += char((v >> shift) & 0xff);
  };
  auto chunk = [&](std::string& png, const char* type, const std::string& data) {
    be32(png, std::uint32_t(data.size()));
    const std::string body = std::string(type, 4) + data;
    png += body;
    be32(png, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
  };
  std::string header;
  be32(header, side);
  be32(header, side);
  header += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey, no interlace
  z_stream z{};
  ASSERT_EQ(deflateInit(&z, 6), Z_OK);
  const std::string row(side + 1, '\0');  // filter byte 0, then the row
  std::string idat;
  std::vector<unsigned char> out(1 << 16);
  for (std::uint32_t y = 0; y <= side; ++y) {
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(row.data()));
    z.avail_in = y < side ? uInt(row.size()) : 0;
    do {
      z.next_out = out.data();
      z.avail_out = uInt(out.size());
      deflate(&z, y < side ? Z_NO_FLUSH : Z_FINISH);
      idat.append(reinterpret_cast<char*>(out.data()), out.size() - z.avail_out);
    } while (z.avail_out == 0);
  }
  deflateEnd(&z);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", idat);
  chunk(png, "IEND", "");
  write_bytes(p, png);
}

// --- what must stay valid -------------------------------------------------------------------------

// No hidden temporary anywhere under `dir`: every file was written whole and renamed, or not at all.
void expect_no_partial_files(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << "left behind: " << e.path();
}

// Every line a complete JSON object; returns how many.
int expect_whole_json_lines(const fs::path& p) {
  std::ifstream in(p);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines)
    EXPECT_TRUE(nlohmann::json::accept(line)) << p << " line " << lines + 1 << " is cut: " << line;
  return lines;
}

// Every image in `dir` decodes.
int expect_complete_images(const fs::path& dir) {
  int images = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    EXPECT_FALSE(cv::imread(e.path().string(), cv::IMREAD_UNCHANGED).empty()) << e.path() << " is not a complete image";
    ++images;
  }
  return images;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// --- the table --------------------------------------------------------------------------------------

struct Row {
  const char* name;                                    // the test's name: what is fed in
  std::function<std::string(const fs::path&)> setup;   // makes the input in the folder; returns the arguments
  int code;                                            // the documented exit code
  const char* message;                                 // an ECMAScript regex the output must match
  std::function<void(const fs::path&)> afterwards;     // what must stay valid; may be empty
  const char* limits = "";                             // shell limits for the child (ulimit -v)
};

// The row's name in test output, not its bytes.
void PrintTo(const Row& row, std::ostream* out) { *out << row.name; }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const std::vector<Row>& rows() {
  static const std::vector<Row> table = {
      // --- missing, empty and undecodable inputs ---
      {"EnhanceMissingPath", [](const fs::path& d) { return "enhance " + q(d / "nope.png") + " -o " + q(d / "out.png"); }, 3,
       "nope\\.png.*no such file", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      {"DetectMissingFolder", [](const fs::path& d) { return "detect " + q(d / "nowhere") + " --backend cpu -q"; }, 3, "nowhere: no such file or folder", {}},
      {"TrackMissingFolder", [](const fs::path& d) { return "track " + q(d / "nowhere") + " --init 1,1,5,5 --backend cpu -q"; }, 3,
       "nowhere: no such file or folder", {}},
      {"RunMissingFolder", [](const fs::path& d) { return "run " + q(d / "nowhere") + " --tracker fct --backend cpu -q"; }, 3, "nowhere: no such file or folder", {}},
      {"EnhanceEmptyFolder",
       [](const fs::path& d) {
         fs::create_directories(d / "in");
         return "enhance " + q(d / "in") + " -o " + q(d / "out") + " --backend cpu -q";
       },
       3, "no images", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out")); }},
      {"DetectFolderOfNonImages",
       [](const fs::path& d) {
         write_bytes(d / "in/notes.txt", "not a frame\n");
         write_bytes(d / "in/data.csv", "1,2,3\n");
         return "detect " + q(d / "in") + " --backend cpu -q";
       },
       3, "no images", {}},
      {"EnhanceZeroByteImage",
       [](const fs::path& d) {
         write_bytes(d / "empty.png", "");
         return "enhance " + q(d / "empty.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       3, "empty\\.png.*empty", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      {"EnhanceRandomBytesImage",
       [](const fs::path& d) {
         write_bytes(d / "noise.png", random_bytes(4096));
         return "enhance " + q(d / "noise.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       3, "noise\\.png", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      {"EnhanceTruncatedPng",
       [](const fs::path& d) {
         write_image(d / "cut.png", textured(64, 48));
         cut_to_a_third(d / "cut.png");
         return "enhance " + q(d / "cut.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       3, "cut\\.png", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      {"EnhanceTruncatedJpeg",
       [](const fs::path& d) {
         write_image(d / "cut.jpg", textured(64, 48));
         cut_to_a_third(d / "cut.jpg");
         return "enhance " + q(d / "cut.jpg") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       3, "cut\\.jpg", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      // The folder goes on past a corrupt file: warned, counted, no output for it, the rest whole.
      {"EnhanceFolderWithCorruptFiles",
       [](const fs::path& d) {
         for (const char* n : {"a.png", "c.png"}) write_image(d / "in" / n, textured(64, 48));
         write_bytes(d / "in/b.png", random_bytes(300));
         write_bytes(d / "in/b2.jpg", "");
         return "enhance " + q(d / "in") + " -o " + q(d / "out") + " --backend cpu -q";
       },
       0, "skipping frame 2.*b\\.png[^]*enhanced 2 frame\\(s\\).*2 corrupt frame",
       [](const fs::path& d) {
         EXPECT_EQ(expect_complete_images(d / "out"), 2);
         EXPECT_FALSE(fs::exists(d / "out/b.png"));
       }},
      {"EnhanceMixedFrameSizes",
       [](const fs::path& d) {
         write_image(d / "in/a.png", textured(64, 48));
         write_image(d / "in/b.png", textured(65, 48));
         return "enhance " + q(d / "in") + " -o " + q(d / "out") + " --backend cpu -q";
       },
       2, "wrote 1 complete frame[^]*b\\.png: image is 65x48",
       [](const fs::path& d) {
         EXPECT_EQ(expect_complete_images(d / "out"), 1);
         EXPECT_FALSE(fs::exists(d / "out/b.png"));
       }},
      {"DetectMixedFrameSizes",
       [](const fs::path& d) {
         sequence(d / "seq", 4);
         write_image(d / "seq/img/0003.png", textured(80, 48));
         return "detect " + q(d / "seq") + " --backend cpu -q --boxes " + q(d / "boxes.jsonl");
       },
       2, "0003\\.png|frame 3", [](const fs::path& d) { EXPECT_EQ(expect_whole_json_lines(d / "boxes.jsonl"), 2); }},
      // run restarts its pipeline at a new size rather than stopping.
      {"RunMixedFrameSizes",
       [](const fs::path& d) {
         sequence(d / "seq", 6);
         write_image(d / "seq/img/0004.png", textured(80, 48));
         return "run " + q(d / "seq") + " --tracker fct --backend cpu -q --json " + q(d / "run.jsonl");
       },
       0, "frame 4 is 80x48.*restarting",
       [](const fs::path& d) { EXPECT_EQ(expect_whole_json_lines(d / "run.jsonl"), 6); }},
      // 16-bit and four-channel images are decoded to 8-bit B,G,R.
      {"Enhance16BitPng",
       [](const fs::path& d) {
         cv::Mat wide;
         textured(64, 48).convertTo(wide, CV_16UC3, 257);
         write_image(d / "wide.png", wide);
         return "enhance " + q(d / "wide.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       0, "", [](const fs::path& d) { EXPECT_EQ(cv::imread((d / "out.png").string(), cv::IMREAD_UNCHANGED).type(), CV_8UC3); }},
      {"EnhanceRgbaPng",
       [](const fs::path& d) {
         cv::Mat rgba;
         cv::Mat channels[] = {textured(64, 48), cv::Mat(48, 64, CV_8UC1, cv::Scalar(128))};
         cv::Mat planes[4];
         cv::split(channels[0], planes);
         planes[3] = channels[1];
         cv::merge(planes, 4, rgba);
         write_image(d / "rgba.png", rgba);
         return "enhance " + q(d / "rgba.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       0, "", [](const fs::path& d) { EXPECT_EQ(cv::imread((d / "out.png").string(), cv::IMREAD_UNCHANGED).channels(), 3); }},
      // 20000 x 20000 in a 1 GB address space: a clear error naming the frame and its size, never an
      // out-of-memory kill (a signal) or "unexpected failure: std::bad_alloc".
      {"EnhanceHugeImageInBoundedMemory",
       [](const fs::path& d) {
         write_huge_png(d / "huge.png");
         return "enhance " + q(d / "huge.png") + " -o " + q(d / "out.png") + " --backend cpu -q";
       },
       2, "huge\\.png: frame 1.* too large for the memory this process may use", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); },
       "ulimit -v 1000000"},
#if AQUAVIS_HAS_VIDEOIO
      // A video cut short: the frames before the cut are written, then exit 6 (input lost).
      {"EnhanceTruncatedVideo",
       [](const fs::path& d) {
         cv::VideoWriter writer((d / "in.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
         for (int i = 0; i < 30; ++i) writer.write(textured(64, 48, i));
         writer.release();
         const std::string bytes = read_bytes(d / "in.avi");
         write_bytes(d / "in.avi", bytes.substr(0, bytes.size() / 2));
         return "enhance " + q(d / "in.avi") + " -o " + q(d / "out.avi") + " --backend cpu -q";
       },
       6, "in\\.avi: the video ended after [0-9]+ of its 30 frames[^]*wrote [0-9]+ complete frame",
       [](const fs::path& d) {
         cv::VideoCapture written((d / "out.avi").string());
         int frames = 0;
         for (cv::Mat m; written.read(m) && !m.empty();) ++frames;
         EXPECT_GT(frames, 0) << "the frames before the cut are kept";
         EXPECT_LT(frames, 30);
       }},
#endif
      // --- bad boxes for --init ---
      {"TrackInitPartlyOutsideIsClipped",
       [](const fs::path& d) { return "track " + q(sequence(d / "seq", 3)) + " --init -5,10,20,20 --tracker fct --backend cpu -q --boxes " + q(d / "b.txt"); },
       0, "", [](const fs::path& d) { EXPECT_EQ(lines_of(d / "b.txt").at(0), "0,10,15,20"); }},
      {"TrackInitZeroSize", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 10,10,0,10 --tracker fct --backend cpu -q"; },
       2, "10,10,0,10.*positive width", {}},
      {"TrackInitNegativeSize", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 10,10,-8,10 --tracker fct --backend cpu -q"; },
       2, "positive width", {}},
      {"TrackInitOutsideTheFrame",
       [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 500,20,10,10 --tracker siam --backend cpu -q --boxes " + q(d / "b.txt"); },
       2, "500,20,10,10 does not overlap the 64x48 frame", [](const fs::path& d) { EXPECT_TRUE(lines_of(d / "b.txt").empty()); }},
      {"TrackInitNaN", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init nan,1,5,5 --tracker fct --backend cpu -q"; },
       2, "nan,1,5,5 must be finite", {}},
      {"TrackInitText", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init ten,1,5,5 --backend cpu -q"; }, 2,
       "--init: 'ten' is not a number", {}},
      {"TrackInitThreeNumbers", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 1,2,3 --backend cpu -q"; }, 2,
       "--init takes four numbers", {}},
      {"TrackInitHugeBoxSiam", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 0,0,1e9,1e9 --tracker siam --backend cpu -q"; },
       2, "0,0,1e\\+09,1e\\+09 covers the whole 64x48 frame", {}},
      {"TrackInitHugeBoxFct", [](const fs::path& d) { return "track " + q(sequence(d / "seq", 2)) + " --init 0,0,1e9,1e9 --tracker fct --backend cpu -q"; },
       2, "covers the whole 64x48 frame", {}},
      // One corrupt frame in 20: 20 rows, the corrupt one repeating the last box.
      {"TrackKeepsTheRowOfACorruptFrame",
       [](const fs::path& d) {
         sequence(d / "seq", 20);
         write_bytes(d / "seq/img/0008.png", random_bytes(200));
         return "track " + q(d / "seq") + " --init 21,17,12,12 --tracker fct --backend cpu -q --boxes " + q(d / "b.txt") + " --json " + q(d / "t.jsonl");
       },
       0, "skipping frame 8.*0008\\.png",
       [](const fs::path& d) {
         const auto rows = lines_of(d / "b.txt");
         ASSERT_EQ(rows.size(), 20u);
         EXPECT_EQ(rows[7], rows[6]);
         EXPECT_EQ(expect_whole_json_lines(d / "t.jsonl"), 20);
         EXPECT_NE(lines_of(d / "t.jsonl")[7].find("\"corrupt\":true"), std::string::npos);
       }},
      {"TrackMissingBackboneFailsAtStartUp",
       [](const fs::path& d) { return "track " + q(sequence(d / "seq", 3)) + " --init 21,17,12,12 --tracker siam --backbone /nonexistent.onnx --backend cpu -q"; },
       kMissingBackboneCode, kMissingBackboneMessage, {}},
      {"RunMissingBackboneFailsAtStartUp",
       [](const fs::path& d) {
         return "run " + q(sequence(d / "seq", 3)) + " --tracker siam --set track.siam.backbone_onnx=/nonexistent.onnx --backend cpu -q --json " + q(d / "r.jsonl");
       },
       kMissingBackboneCode, kMissingBackboneMessage,
       [](const fs::path& d) { EXPECT_EQ(expect_whole_json_lines(d / "r.jsonl"), 0) << "before frame 1"; }},
      {"RunRandomBytesBackbone",
       [](const fs::path& d) {
         write_bytes(d / "bad.onnx", random_bytes(1000));
         return "run " + q(sequence(d / "seq", 3)) + " --tracker siam --set track.siam.backbone_onnx=" + q(d / "bad.onnx") + " --backend cpu -q";
       },
       2, kBrokenBackboneMessage, {}},
      // --- configuration files ---
      {"RunMalformedYaml",
       [](const fs::path& d) {
         write_bytes(d / "c.yaml", "detect: [unclosed\n  every: 2\n");
         return "run --config " + q(d / "c.yaml") + " --frames 2 --backend cpu -q";
       },
       2, "c\\.yaml:2:[0-9]+: not valid YAML", {}},
      {"RunUnknownKey",
       [](const fs::path& d) {
         write_bytes(d / "c.yaml", "detect:\n  evrey: 2\n");
         return "run --config " + q(d / "c.yaml") + " --frames 2 --backend cpu -q";
       },
       2, "c\\.yaml.*evrey", {}},
      {"ConfigWrongType",
       [](const fs::path& d) {
         write_bytes(d / "c.yaml", "detect:\n  every: often\n");
         return "config --check " + q(d / "c.yaml");
       },
       2, "c\\.yaml.*detect\\.every", {}},
      {"ConfigOutOfRange",
       [](const fs::path& d) {
         write_bytes(d / "c.yaml", "track:\n  verify_frames: 3000000000\n");
         return "config --check " + q(d / "c.yaml");
       },
       2, "track\\.verify_frames: 3000000000 is out of range", {}},
      {"ConfigMissingFile", [](const fs::path& d) { return "config --check " + q(d / "none.yaml"); }, 3, "none\\.yaml: no such file", {}},
      {"ConfigZeroByteFile",
       [](const fs::path& d) {
         write_bytes(d / "c.yaml", "");
         return "config --check " + q(d / "c.yaml");
       },
       0, "c\\.yaml: ok", {}},
      // --- ground truth ---
      {"EvalTrackEmptyGroundTruth",
       [](const fs::path& d) {
         sequence(d / "seq", 5, 0);
         return "eval track " + q(d / "seq") + " --tracker fct --backend cpu";
       },
       3, "groundtruth_rect\\.txt: no ground-truth rows", {}},
      {"EvalTrackShortRow",
       [](const fs::path& d) {
         sequence(d / "seq", 5);
         write_bytes(d / "seq/groundtruth_rect.txt", "5,17,12,12\n7,17,12\n");
         return "eval track " + q(d / "seq") + " --tracker fct --backend cpu";
       },
       3, "groundtruth_rect\\.txt:2: expected 4 \\(x,y,w,h\\) or 8 \\(polygon\\) values, got 3", {}},
      {"EvalTrackNonNumericRow",
       [](const fs::path& d) {
         sequence(d / "seq", 5);
         write_bytes(d / "seq/groundtruth_rect.txt", "5,17,12,12\n7,17,twelve,12\n");
         return "eval track " + q(d / "seq") + " --tracker fct --backend cpu";
       },
       3, "groundtruth_rect\\.txt:2: 'twelve' is not a number", {}},
      {"EvalTrackSevenValuePolygon",
       [](const fs::path& d) {
         sequence(d / "seq", 5, 0);
         fs::remove(d / "seq/groundtruth_rect.txt");
         write_bytes(d / "seq/groundtruth.txt", "1,1,10,1,10,10,1\n");
         return "eval track " + q(d / "seq") + " --tracker fct --backend cpu";
       },
       3, "groundtruth\\.txt:1: .*got 7", {}},
      {"EvalTrackFewerRowsThanFrames",
       [](const fs::path& d) { return "eval track " + q(sequence(d / "seq", 20, 5)) + " --tracker fct --backend cpu --json " + q(d / "e.json"); },
       0, "seq: 20 frames but 5 ground-truth rows: only frames 1\\.\\.5 are tracked and scored",
       [](const fs::path& d) {
         std::ifstream in(d / "e.json");
         const auto j = nlohmann::json::parse(in);
         EXPECT_NE(j["sequences"][0]["warning"].get<std::string>().find("only frames 1..5"), std::string::npos) << j.dump(1);
       }},
      {"EvalTrackMoreRowsThanFrames",
       [](const fs::path& d) { return "eval track " + q(sequence(d / "seq", 20, 40)) + " --tracker fct --backend cpu --markdown " + q(d / "e.md"); },
       0, "seq: 40 ground-truth rows but 20 frames: frames 1\\.\\.20 are scored, rows 21\\.\\.40 have no frame",
       [](const fs::path& d) { EXPECT_NE(read_bytes(d / "e.md").find("rows 21..40 have no frame"), std::string::npos); }},
      {"EvalDetectMissingGroundTruth",
       [](const fs::path& d) {
         for (int t = 1; t <= 4; ++t) write_image(d / "cd" / ("input/in00000" + std::to_string(t) + ".png"), textured(64, 48, t));
         return "eval detect " + q(d / "cd") + " --backend cpu -q --json " + q(d / "d.json");
       },
       3, "cd/groundtruth: no ground-truth masks", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "d.json")) << "no report file for a failed run"; }},
      {"DetectFolderWithCorruptFrames",
       [](const fs::path& d) {
         sequence(d / "seq", 8);
         write_bytes(d / "seq/img/0003.png", "");
         write_image(d / "seq/img/0006.jpg", textured(64, 48));
         fs::remove(d / "seq/img/0006.png");
         cut_to_a_third(d / "seq/img/0006.jpg");
         return "detect " + q(d / "seq") + " --backend cpu -q --masks " + q(d / "masks") + " --boxes " + q(d / "boxes.jsonl");
       },
       0, "skipping frame 3.*0003\\.png: the file is empty[^]*skipping frame 6.*0006\\.jpg: truncated JPEG",
       [](const fs::path& d) {
         EXPECT_EQ(expect_whole_json_lines(d / "boxes.jsonl"), 6);
         EXPECT_EQ(expect_complete_images(d / "masks"), 6);
         EXPECT_NE(lines_of(d / "boxes.jsonl").at(2).find("\"frame\":4"), std::string::npos) << "frame numbers keep the skipped slot";
       }},
      {"RunSequenceWithACorruptFrame",
       [](const fs::path& d) {
         sequence(d / "seq", 6);
         write_bytes(d / "seq/img/0002.png", random_bytes(100));
         return "run " + q(d / "seq") + " --tracker fct --backend cpu -q --json " + q(d / "run.jsonl");
       },
       0, "skipping frame 2[^]*1 corrupt frame\\(s\\) skipped \\(frame 2\\)",
       [](const fs::path& d) {
         EXPECT_EQ(expect_whole_json_lines(d / "run.jsonl"), 5);
         EXPECT_NE(lines_of(d / "run.jsonl").at(1).find("\"frame\":3"), std::string::npos);
       }},
      // --- unwritable outputs ---
      {"DetectBoxesToAFullDisk", [](const fs::path& d) { return "detect " + q(sequence(d / "seq", 3)) + " --backend cpu -q --boxes /dev/full"; }, 3,
       "/dev/full: cannot write \\(disk full\\?\\)", {}},
      {"TrackJsonToAFullDisk",
       [](const fs::path& d) { return "track " + q(sequence(d / "seq", 3)) + " --init 21,17,12,12 --tracker fct --backend cpu -q --json /dev/full"; }, 3,
       "/dev/full: cannot write \\(disk full\\?\\)", {}},
      {"TrackBoxesToAFullDisk",
       [](const fs::path& d) { return "track " + q(sequence(d / "seq", 3)) + " --init 21,17,12,12 --tracker fct --backend cpu -q --boxes /dev/full"; }, 3,
       "/dev/full: cannot write \\(disk full\\?\\)", {}},
      {"RunSummaryToAFullDisk", [](const fs::path&) { return "run --frames 3 --tracker fct --backend cpu -q > /dev/full"; }, 3,
       "cannot write standard output \\(disk full\\?\\)", {}},
      {"ConfigDumpToAFullDisk", [](const fs::path&) { return "config --dump > /dev/full"; }, 3, "cannot write standard output", {}},
      {"DevicesToAFullDisk", [](const fs::path&) { return "devices > /dev/full"; }, 3, "cannot write standard output", {}},
      {"EvalTrackJsonToAFullDisk",
       [](const fs::path& d) { return "eval track " + q(sequence(d / "seq", 6)) + " --tracker fct --backend cpu --json /dev/full"; }, 3,
       "--json /dev/full: cannot write \\(disk full\\?\\)", {}},
      {"EvalDetectJsonToAFullDisk",
       [](const fs::path& d) {
         for (int t = 1; t <= 4; ++t) {
           write_image(d / "cd" / ("input/in00000" + std::to_string(t) + ".png"), textured(64, 48, t));
           write_image(d / "cd" / ("groundtruth/gt00000" + std::to_string(t) + ".png"), cv::Mat(48, 64, CV_8UC1, cv::Scalar(0)));
         }
         return "eval detect " + q(d / "cd") + " --backend cpu -q --json /dev/full --markdown " + q(d / "d.md");
       },
       3, "--json /dev/full: cannot write \\(disk full\\?\\)", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "d.md")); }},
      {"EvalTrackMarkdownInAMissingFolder",
       [](const fs::path& d) { return "eval track " + q(sequence(d / "seq", 6)) + " --tracker fct --backend cpu --markdown " + q(d / "no/such/e.md"); },
       3, "--markdown .*no folder", {}},
      {"RunJsonInAMissingFolder",
       [](const fs::path& d) { return "run " + q(sequence(d / "seq", 3)) + " --tracker fct --backend cpu -q --json " + q(d / "no/such/r.jsonl"); }, 3,
       "r\\.jsonl: cannot write", {}},
      {"EnhanceIntoAMissingFolder",
       [](const fs::path& d) {
         write_image(d / "in.png", textured(64, 48));
         return "enhance " + q(d / "in.png") + " -o " + q(d / "no/such/out.png") + " --backend cpu -q";
       },
       3, "out\\.png: the output folder .*no/such does not exist", {}},
      // A read-only folder (the test may run as root, which writes anywhere: the child then runs as nobody).
      {"DetectMasksIntoAReadOnlyFolder",
       [](const fs::path& d) {
         sequence(d / "seq", 3);
         fs::create_directories(d / "ro");
         fs::permissions(d, fs::perms::all);  // nobody must reach the inputs, not write the folder
         fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                                       fs::perms::others_read | fs::perms::others_exec);
         return "detect " + q(d / "seq") + " --backend cpu -q --masks " + q(d / "ro/masks");
       },
       3, "ro/masks", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "ro/masks")); }},
      {"EnhanceIntoAReadOnlyFolder",
       [](const fs::path& d) {
         for (const char* n : {"a.png", "b.png"}) write_image(d / "in" / n, textured(64, 48));
         fs::create_directories(d / "ro/out");
         fs::permissions(d, fs::perms::all);
         fs::permissions(d / "ro/out", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                                           fs::perms::others_read | fs::perms::others_exec);
         return "enhance " + q(d / "in") + " -o " + q(d / "ro/out") + " --backend cpu -q";
       },
       3, "ro/out/a\\.png", [](const fs::path& d) { EXPECT_TRUE(fs::is_empty(d / "ro/out")); }},
      // --- stereo ---
      {"StereoMissingRight",
       [](const fs::path& d) {
         write_image(d / "l.png", textured(64, 48));
         return "stereo " + q(d / "l.png") + " " + q(d / "r.png") + " --disparity " + q(d / "out.png") + " --backend cpu -q";
       },
       3, "r\\.png: no such file or folder", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
      {"StereoPairsOfDifferentSizes",
       [](const fs::path& d) {
         write_image(d / "l.png", textured(64, 48));
         write_image(d / "r.png", textured(80, 48));
         return "stereo " + q(d / "l.png") + " " + q(d / "r.png") + " --disparity " + q(d / "out.png") + " --backend cpu -q";
       },
       2, "left 64x48x3 u8 and right 80x48x3 u8 differ in size", [](const fs::path& d) { EXPECT_FALSE(fs::exists(d / "out.png")); }},
  };
  return table;
}

class BadInput : public testing::TestWithParam<Row> {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aquavis_bad_input_" + std::to_string(::getpid()) + "_" + GetParam().name);
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(dir, ec)) fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir, ec);
  }
  fs::path dir;
};

// A row that writes into a read-only folder runs as nobody when the test runs as root (who may write anywhere).
bool writes_read_only(const Row& row) { return std::string(row.name).find("ReadOnly") != std::string::npos; }

TEST_P(BadInput, ExitsWithItsCodeAndMessageAndKeepsWhatWasWritten) {
  const Row& row = GetParam();
  const std::string args = row.setup(dir);
  if (HasFatalFailure()) return;
  std::string prefix;
  if (writes_read_only(row) && ::geteuid() == 0) {
    if (std::system("command -v setpriv > /dev/null") != 0) GTEST_SKIP() << "running as root without setpriv: no read-only folder";
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
#ifdef __SANITIZE_ADDRESS__
  // ASan reserves terabytes of shadow address space at start, so no ulimit -v can apply to its
  // binaries; the plain build runs these rows.
  if (*row.limits) GTEST_SKIP() << "an address-space limit under AddressSanitizer (the plain build runs this row)";
#endif
  const Outcome r = run_aquavis(args, row.limits, prefix);
  SCOPED_TRACE("aquavis " + args);
  EXPECT_EQ(r.code, row.code) << r.output;
  EXPECT_LT(r.code, 128) << "ended by a signal\n" << r.output;
  EXPECT_EQ(r.output.find("unexpected failure"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Assertion failed"), std::string::npos) << "OpenCV's text instead of ours\n" << r.output;
  if (*row.message) {
    EXPECT_TRUE(std::regex_search(r.output, std::regex(row.message))) << "wanted /" << row.message << "/\n" << r.output;
  }
  if (row.afterwards) row.afterwards(dir);
  expect_no_partial_files(dir);
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, testing::ValuesIn(rows()), [](const testing::TestParamInfo<Row>& row) { return std::string(row.param.name); });

// --- stop signals mid-run -----------------------------------------------------------------------------

// Ctrl-C (SIGINT) or SIGTERM in the middle of a long job: the current frame finished, the summary
// printed, exit 130 / 143 (by exit(), not killed by the signal), every file written whole and no
// temporary left.
class StopMidRun : public testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aquavis_stop_" + std::to_string(::getpid()) + "_" +
                                       testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    // A long input made cheaply: one 320x240 frame, linked 600 times (seconds of work for each command).
    write_image(dir / "frame.png", textured(320, 240));
    fs::create_directories(dir / "seq/img");
    std::ofstream gt(dir / "seq/groundtruth_rect.txt");
    for (int t = 1; t <= kFrames; ++t) {
      char name[32];
      std::snprintf(name, sizeof name, "%05d.png", t);
      fs::create_symlink(dir / "frame.png", dir / "seq/img" / name);
      gt << "5,81,12,12\n";
    }
  }
  void TearDown() override { fs::remove_all(dir); }

  struct Stopped {
    bool exited = false;  // by exit(), not by the signal's default action
    int code = -1;
    std::string output;
  };
  // Runs the command, sends `signal` once `started` holds (polled; 60 s at most), and waits for it.
  Stopped stop(const std::string& args, int signal, const std::function<bool()>& started) const {
    const fs::path log = dir / "log.txt";
    const std::string cmd = std::string("exec ") + AQUAVIS_EXE + " " + args + " > '" + log.string() + "' 2>&1";
    const pid_t child = fork();
    if (child == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 600 && !started(); ++i) usleep(100000);
    kill(child, signal);
    int status = 0;
    waitpid(child, &status, 0);
    return {WIFEXITED(status), WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_bytes(log)};
  }
  static int lines_in(const fs::path& p) { return int(lines_of(p).size()); }
  static constexpr int kFrames = 600;
  fs::path dir;
};

TEST_F(StopMidRun, EnhanceFinishesTheCurrentImageAndLeavesNoPartialFile) {
  const auto r = stop("enhance " + q(dir / "seq/img") + " -o " + q(dir / "out") + " --backend cpu -q", SIGINT,
                      [&] { return fs::exists(dir / "out") && !fs::is_empty(dir / "out"); });
  EXPECT_TRUE(r.exited) << "killed by the signal\n" << r.output;
  EXPECT_EQ(r.code, 130) << r.output;
  EXPECT_NE(r.output.find("SIGINT (Ctrl-C): stopping after"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ended: interrupted by SIGINT"), std::string::npos) << r.output;
  const int written = expect_complete_images(dir / "out");
  EXPECT_GT(written, 0);
  EXPECT_LT(written, kFrames);
  expect_no_partial_files(dir);
}

TEST_F(StopMidRun, DetectKeepsWholeLinesAndMasks) {
  const auto r = stop("detect " + q(dir / "seq") + " --backend cpu -q --masks " + q(dir / "masks") + " --boxes " + q(dir / "d.jsonl"), SIGTERM,
                      [&] { return lines_in(dir / "d.jsonl") > 0; });
  EXPECT_TRUE(r.exited) << r.output;
  EXPECT_EQ(r.code, 143) << r.output;
  EXPECT_NE(r.output.find("ended: interrupted by SIGTERM"), std::string::npos) << r.output;
  const int lines = expect_whole_json_lines(dir / "d.jsonl");
  EXPECT_LT(lines, kFrames);
  EXPECT_EQ(lines, expect_complete_images(dir / "masks")) << "a mask for every line";
  expect_no_partial_files(dir);
}

TEST_F(StopMidRun, TrackKeepsWholeRows) {
  const auto r = stop("track " + q(dir / "seq") + " --init 4,80,12,12 --tracker fct --backend cpu -q --json " + q(dir / "t.jsonl") + " --boxes " +
                          q(dir / "b.txt"),
                      SIGINT, [&] { return lines_in(dir / "t.jsonl") > 0; });
  EXPECT_TRUE(r.exited) << r.output;
  EXPECT_EQ(r.code, 130) << r.output;
  EXPECT_NE(r.output.find("track: "), std::string::npos) << "the summary\n" << r.output;
  EXPECT_EQ(expect_whole_json_lines(dir / "t.jsonl"), lines_in(dir / "b.txt"));
}

TEST_F(StopMidRun, EvalDetectStopsWithoutAReportFile) {
  write_image(dir / "mask.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
  fs::create_directories(dir / "cd/input");
  fs::create_directories(dir / "cd/groundtruth");
  for (int t = 1; t <= kFrames; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", t);
    fs::create_symlink(dir / "frame.png", dir / "cd/input" / ("in" + std::string(name)));
    fs::create_symlink(dir / "mask.png", dir / "cd/groundtruth" / ("gt" + std::string(name)));
  }
  const auto r = stop("eval detect " + q(dir / "cd") + " --backend cpu -q --json " + q(dir / "d.json"), SIGTERM,
                      [&] { return read_bytes(dir / "log.txt").find("device:") != std::string::npos && (usleep(300000), true); });
  EXPECT_TRUE(r.exited) << r.output;
  EXPECT_EQ(r.code, 143) << r.output;
  EXPECT_NE(r.output.find("SIGTERM: stopping after 0 of 1 sequences"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "d.json"));
  expect_no_partial_files(dir);
}

TEST_F(StopMidRun, EvalTrackSummarisesWhatItFinishedAndWritesNoReport) {
  const auto r = stop("eval track " + q(dir / "seq") + " --tracker fct --backend cpu --json " + q(dir / "e.json"), SIGINT,
                      [&] { return read_bytes(dir / "log.txt").find("device:") != std::string::npos && (usleep(300000), true); });
  EXPECT_TRUE(r.exited) << r.output;
  EXPECT_EQ(r.code, 130) << r.output;
  EXPECT_NE(r.output.find("SIGINT (Ctrl-C): stopping after 0 of 1 sequences"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "e.json"));
  expect_no_partial_files(dir);
}

}  // namespace
