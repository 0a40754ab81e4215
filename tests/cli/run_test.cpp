// aquavis run on every kind of input and every kind of bad input, with data the tests make: the
// configuration file and its overrides, timestamps, the outputs, corrupt and resized frames, truncated
// videos, streams that drop, cameras and streams that do not exist, and Ctrl-C.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "command.hpp"

namespace fs = std::filesystem;

namespace {

using aquavis::test::run_aquavis;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A flat background with a bright textured square moving right from frame 5 (1-based t).
cv::Mat scene_frame(int t, int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(70, 90, 110));
  if (t >= 5) {
    const cv::Rect box(4 + 2 * t, h / 3, 16, 16);
    for (int y = 0; y < box.height; ++y)
      for (int x = 0; x < box.width; ++x)
        if (box.x + x < w) m.at<cv::Vec3b>(box.y + y, box.x + x) = (x / 4 + y / 4) % 2 ? cv::Vec3b(240, 240, 240) : cv::Vec3b(20, 20, 20);
  }
  return m;
}

void write_video(const fs::path& p, int frames, int w = 96, int h = 72, double fps = 10) {
  cv::VideoWriter writer(p.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, cv::Size(w, h));
  ASSERT_TRUE(writer.isOpened()) << p;
  for (int t = 1; t <= frames; ++t) writer.write(scene_frame(t, w, h));
}

void write_folder(const fs::path& dir, int first, int last, int w, int h) {
  fs::create_directories(dir);
  for (int t = first; t <= last; ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", t);
    cv::imwrite((dir / name).string(), scene_frame(t, w, h));
  }
}

// The first half of a file's bytes: what a stream that drops midway delivers.
std::string first_half_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  return bytes.substr(0, bytes.size() / 2);
}

// Keeps the first `fraction` of a file.
void truncate_copy(const fs::path& from, const fs::path& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(to, std::ios::binary) << bytes.substr(0, std::size_t(double(bytes.size()) * fraction));
}

// Every line is a complete JSON object; returns them.
std::vector<nlohmann::json> json_lines(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) {
    EXPECT_NO_THROW(out.push_back(nlohmann::json::parse(line))) << "line " << out.size() + 1 << ": " << line;
  }
  return out;
}

int count_modes(const std::vector<nlohmann::json>& lines, const std::string& mode) {
  int n = 0;
  for (const auto& l : lines) n += l["mode"] == mode;
  return n;
}

class Run : public aquavis::test::ScratchDir {};

TEST_F(Run, TheDumpedConfigurationChecksAndRunsAsTheDefaults) {
  const fs::path yaml = dir / "defaults.yaml";
  auto r = run_aquavis("config --dump > " + yaml.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(yaml);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_TRUE(contains(text, "    # q: spectral density")) << "a comment above track.kalman.process_noise";
  EXPECT_TRUE(contains(text, "    process_noise: 3\n"));
  r = run_aquavis("config --check " + yaml.string());
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "ok")) << r.output;
  r = run_aquavis("config --check " + yaml.string() + " --dump");
  EXPECT_EQ(r.output, text);
  r = run_aquavis("run --frames 20 -q --backend cpu --config " + yaml.string() + " --json " + (dir / "a.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = run_aquavis("run --frames 20 -q --backend cpu --json " + (dir / "b.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto a = json_lines(dir / "a.jsonl"), b = json_lines(dir / "b.jsonl");
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(b.size(), 20u);
  for (std::size_t i = 0; i < a.size(); ++i) {  // the same decisions, frame by frame
    EXPECT_EQ(a[i]["mode"], b[i]["mode"]) << i;
    EXPECT_EQ(a[i]["track"], b[i]["track"]) << i;
    EXPECT_EQ(a[i]["regions"], b[i]["regions"]) << i;
  }
  EXPECT_GT(count_modes(a, "track"), 0);
}

TEST_F(Run, OptionsOverrideTheConfigurationFile) {
  std::ofstream(dir / "sleepy.yaml") << "# never wakes\nwake:\n  frames: 1000\ntrack:\n  kalman:\n    model: ca\n";
  const std::string base = "run --frames 20 -q --backend cpu --config " + (dir / "sleepy.yaml").string();
  auto r = run_aquavis(base + " --json " + (dir / "file.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(count_modes(json_lines(dir / "file.jsonl"), "track"), 0) << "wake.frames 1000 from the file";
  r = run_aquavis(base + " --wake-frames 3 --json " + (dir / "option.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GT(count_modes(json_lines(dir / "option.jsonl"), "track"), 0) << "--wake-frames 3 overrides the file";
  r = run_aquavis(base + " --set wake.frames=3 --json " + (dir / "set.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GT(count_modes(json_lines(dir / "set.jsonl"), "track"), 0) << "--set overrides the file";
}

TEST_F(Run, BadConfigurationsNameTheFileAndTheKey) {
  struct Case {
    std::string yaml, expected;
  };
  const std::vector<Case> cases{
      {"track:\n  kalman:\n    process_noise: -2\n", ":3: track.kalman.process_noise: -2 is out of range (must be > 0)"},
      {"track:\n  kalman:\n    procss_noise: 1\n", ":3: track.kalman.procss_noise: unknown key"},
      {"detect:\n  background:\n    history: lots\n", ":3: detect.background.history: expected an integer, got 'lots'"},
      {"track: {fct: {min_rects: 4, max_rects: 2}}\n", ": FCT: rectangles per feature"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path yaml = dir / ("bad" + std::to_string(i) + ".yaml");
    std::ofstream(yaml) << cases[i].yaml;
    const auto r = run_aquavis("run -q --backend cpu --frames 2 --config " + yaml.string() + " --json " + (dir / "x.jsonl").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, yaml.string() + cases[i].expected)) << r.output << "\nexpected: " << cases[i].expected;
    EXPECT_FALSE(fs::exists(dir / "x.jsonl")) << "a bad configuration fails before any output";
  }
  auto r = run_aquavis("run -q --config " + (dir / "missing.yaml").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "missing.yaml: no such file")) << r.output;
  r = run_aquavis("run -q --kalman fast");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--kalman: track.kalman.model: 'fast' is not one of cv | ca | imm | off")) << r.output;
  r = run_aquavis("run -q --set track.kalman=cv");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run_aquavis("run -q --set novalue");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "KEY=VALUE")) << r.output;
}

TEST_F(Run, TheTrackerIsAChoiceThatRejectsUnknownNames) {
  // The default: the learned tracker, named in the log and on every tracked JSON line.
  auto r = run_aquavis("run -q --backend cpu --frames 20 --json " + (dir / "nano.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "tracker: nano (")) << r.output;
  const auto nano = json_lines(dir / "nano.jsonl");
  EXPECT_GT(count_modes(nano, "track"), 0);
  for (const auto& line : nano) {
    if (line["track"].is_null()) continue;
    EXPECT_EQ(line["track"]["tracker"].get<std::string>().rfind("nano (", 0), 0u) << line;
  }
  r = run_aquavis("run -q --backend cpu --frames 20 --tracker fct --json " + (dir / "fct.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GT(count_modes(json_lines(dir / "fct.jsonl"), "track"), 0);
  EXPECT_EQ(json_lines(dir / "fct.jsonl").back()["track"]["tracker"], "fct");
  r = run_aquavis("run -q --backend cpu --frames 20 --tracker siam --json " + (dir / "siam.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_GT(count_modes(json_lines(dir / "siam.jsonl"), "track"), 0);
  r = run_aquavis("run -q --tracker kcf");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--tracker: track.tracker: 'kcf' is not one of fct | siam")) << r.output;
  r = run_aquavis("run --help");
  EXPECT_TRUE(contains(r.output, "--tracker fct|siam")) << r.output;
  EXPECT_TRUE(contains(r.output, "Exit codes")) << r.output;
  EXPECT_TRUE(contains(r.output, "130 Ctrl-C")) << r.output;
}

TEST_F(Run, AVideoGivesTimestampsTracksAndEveryOutput) {
  write_video(dir / "in.avi", 30);
  const auto ok = run_aquavis("run " + (dir / "in.avi").string() + " --backend cpu -q --no-enhance --json " + (dir / "run.jsonl").string() +
                              " --video " + (dir / "annotated.avi").string() + " --masks " + (dir / "masks").string());
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(contains(ok.output, "t from the stream's timestamps")) << ok.output;
  EXPECT_TRUE(contains(ok.output, "ended: end of input")) << ok.output;
  const auto lines = json_lines(dir / "run.jsonl");
  ASSERT_EQ(lines.size(), 30u);
  EXPECT_DOUBLE_EQ(lines[0]["t"].get<double>(), 0.0);
  EXPECT_NEAR(lines[1]["t"].get<double>(), 0.1, 1e-9);  // 10 fps: the container's timestamps
  EXPECT_NEAR(lines[29]["t"].get<double>(), 2.9, 1e-9);
  EXPECT_GT(count_modes(lines, "track"), 0) << "the moving square wakes the tracker";
  for (const auto& l : lines) {
    for (const char* field : {"frame", "t", "mode", "regions", "track", "guidance", "ms"}) EXPECT_TRUE(l.contains(field)) << field;
    if (l["mode"] == "track") {
      EXPECT_FALSE(l["track"].is_null());
    }
  }
  cv::VideoCapture annotated((dir / "annotated.avi").string());
  int frames = 0;
  for (cv::Mat m; annotated.read(m) && !m.empty(); ++frames) EXPECT_EQ(m.cols, 96);
  EXPECT_EQ(frames, 30);
  const cv::Mat mask = cv::imread((dir / "masks/frame_000020.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(mask.cols, 96);
  EXPECT_GT(cv::countNonZero(mask), 50) << "the square at frame 20";
}

TEST_F(Run, AnnotatedFramesGoToAFolderWhenTheNameIsNotAVideo) {
  write_folder(dir / "seq", 1, 12, 80, 60);
  const auto r = run_aquavis("run " + (dir / "seq").string() + " --backend cpu -q --video " + (dir / "annotated").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat first = cv::imread((dir / "annotated/000001.png").string());
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.cols, 80);
  EXPECT_TRUE(fs::exists(dir / "annotated/000012.png"));
}

TEST_F(Run, AnImageSequenceSkipsACorruptFrameAndUsesItsFrameRate) {
  write_folder(dir / "seq", 1, 25, 80, 60);
  std::ofstream(dir / "seq/000015.png", std::ios::trunc) << "not a png";
  const auto r = run_aquavis("run " + (dir / "seq").string() + " --backend cpu -q --fps 10 --json " + (dir / "run.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "skipping frame 15")) << r.output;
  EXPECT_TRUE(contains(r.output, "000015.png")) << r.output;
  EXPECT_TRUE(contains(r.output, "run: 1 corrupt frame(s) skipped")) << r.output;
  EXPECT_TRUE(contains(r.output, "t from frame index / frame rate")) << r.output;
  const auto lines = json_lines(dir / "run.jsonl");
  ASSERT_EQ(lines.size(), 24u);
  EXPECT_NEAR(lines[13]["t"].get<double>(), 1.3, 1e-9);  // 000014.png
  EXPECT_NEAR(lines[14]["t"].get<double>(), 1.5, 1e-9);  // 000016.png: the corrupt file keeps its slot in time
  EXPECT_EQ(lines[14]["frame"], 16);                     // frame numbers are positions in the input, as t
}

TEST_F(Run, AFrameSizeChangeRestartsThePipelineWithAWarning) {
  write_folder(dir / "seq", 1, 14, 96, 72);
  write_folder(dir / "seq", 15, 26, 80, 60);
  const auto r = run_aquavis("run " + (dir / "seq").string() + " --backend cpu -q --json " + (dir / "run.jsonl").string() + " --video " +
                             (dir / "annotated.avi").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "frame 15 is 80x60x3 u8 but the input was 96x72x3 u8 until now: restarting the pipeline")) << r.output;
  EXPECT_TRUE(contains(r.output, "run: 1 frame size change(s)")) << r.output;
  const auto lines = json_lines(dir / "run.jsonl");
  ASSERT_EQ(lines.size(), 26u);
  EXPECT_EQ(lines[14]["mode"], "detect") << "a restarted pipeline starts in detect mode";
  cv::VideoCapture annotated((dir / "annotated.avi").string());
  int frames = 0;
  for (cv::Mat m; annotated.read(m) && !m.empty(); ++frames) EXPECT_EQ(m.cols, 96) << "a video keeps its first size";
  EXPECT_EQ(frames, 26);
}

TEST_F(Run, MissingAndUnreadableInputsAreInputErrors) {
  auto r = run_aquavis("run " + (dir / "nothing.avi").string() + " -q --backend cpu --json " + (dir / "x.jsonl").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "nothing.avi: no such file")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.jsonl"));
  std::ofstream(dir / "garbage.avi") << std::string(5000, 'x');
  r = run_aquavis("run " + (dir / "garbage.avi").string() + " -q --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "garbage.avi")) << r.output;
  std::ofstream(dir / "garbage.png") << "not an image";
  r = run_aquavis("run " + (dir / "garbage.png").string() + " -q --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "garbage.png")) << r.output;
  r = run_aquavis("run -q --backend cpu --frames 3 --json " + (dir / "no/such/folder/x.jsonl").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "x.jsonl: cannot write")) << r.output;
}

TEST_F(Run, ATruncatedVideoIsALostInputWithItsFramesKept) {
  write_video(dir / "full.avi", 40);
  truncate_copy(dir / "full.avi", dir / "cut.avi", 0.5);
  const auto r = run_aquavis("run " + (dir / "cut.avi").string() + " --backend cpu -q --json " + (dir / "run.jsonl").string());
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_TRUE(contains(r.output, "cut.avi: the video ended after")) << r.output;
  EXPECT_TRUE(contains(r.output, "of its 40 frames")) << r.output;
  EXPECT_TRUE(contains(r.output, "ended: input lost")) << r.output;
  EXPECT_TRUE(contains(r.output, "total ms p50")) << "the summary is printed: " << r.output;
  const auto lines = json_lines(dir / "run.jsonl");
  EXPECT_GT(lines.size(), 10u);
  EXPECT_LT(lines.size(), 40u);
  EXPECT_EQ(lines.back()["frame"], int(lines.size()));
}

TEST_F(Run, OtherCommandsStopOnATruncatedVideoWithTheFramesWritten) {
  write_video(dir / "full.avi", 40);
  truncate_copy(dir / "full.avi", dir / "cut.avi", 0.5);
  auto r = run_aquavis("enhance " + (dir / "cut.avi").string() + " -o " + (dir / "out.avi").string() + " --backend cpu -q");
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_TRUE(contains(r.output, "complete frame(s)")) << r.output;
  r = run_aquavis("detect " + (dir / "cut.avi").string() + " --backend cpu -q --boxes " + (dir / "boxes.jsonl").string());
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_TRUE(contains(r.output, "of its 40 frames")) << r.output;
  EXPECT_GT(json_lines(dir / "boxes.jsonl").size(), 10u);
}

TEST_F(Run, CamerasAndStreamsThatCannotBeOpenedAreInputErrors) {
  auto r = run_aquavis("run /dev/video99 -q --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "/dev/video99: no such camera device")) << r.output;
  r = run_aquavis("run 99 -q --backend cpu");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "no camera with index 99")) << r.output;
  const auto start = std::chrono::steady_clock::now();
  r = run_aquavis("run rtsp://127.0.0.1:1/x -q --backend cpu --open-timeout 2");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "rtsp://127.0.0.1:1/x: cannot open the stream")) << r.output;
  EXPECT_LT(seconds, 10.0) << "the open timeout bounds the wait";
}

// An HTTP server on 127.0.0.1 that sends `body` to each request and then hangs up: a network stream that
// drops when the bytes run out. After `connections` requests it stops listening (connections refused).
class DroppingHttpServer {
 public:
  explicit DroppingHttpServer(std::string body, int connections = 1000) : body_(std::move(body)), connections_(connections) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    ::listen(fd_, 4);
    thread_ = std::thread([this] { serve(); });
  }
  ~DroppingHttpServer() {
    stop_ = true;
    stop_listening();  // (unless the thread did after its last connection); wakes a pending accept()
    thread_.join();
  }
  int port() const { return port_; }

 private:
  void serve() {
    for (int served = 0; !stop_; ++served) {
      if (served == connections_) return stop_listening();
      const int client = ::accept(fd_, nullptr, nullptr);
      if (client < 0) return;
      char request[4096];
      (void)::recv(client, request, sizeof request, 0);
      const std::string head = "HTTP/1.0 200 OK\r\nContent-Type: video/x-msvideo\r\nConnection: close\r\n\r\n";
      (void)::send(client, head.data(), head.size(), MSG_NOSIGNAL);
      (void)::send(client, body_.data(), body_.size(), MSG_NOSIGNAL);
      ::close(client);
    }
  }
  void stop_listening() {
    const int fd = fd_.exchange(-1);
    if (fd < 0) return;
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
  }
  std::string body_;
  int connections_;
  std::atomic<int> fd_{-1};
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST_F(Run, ANetworkStreamThatDropsMidwayIsALostInput) {
  write_video(dir / "full.avi", 40);
  const std::string half = first_half_of(dir / "full.avi");
  const DroppingHttpServer server(half);
  const auto r = run_aquavis("run http://127.0.0.1:" + std::to_string(server.port()) + "/live.avi --backend cpu -q --open-timeout 5 " +
                             "--read-timeout 5 --json " + (dir / "run.jsonl").string());
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_TRUE(contains(r.output, "input lost")) << r.output;
  EXPECT_TRUE(contains(r.output, "network stream")) << r.output;
  const auto lines = json_lines(dir / "run.jsonl");
  EXPECT_GT(lines.size(), 5u) << r.output;
  EXPECT_LT(lines.size(), 40u) << r.output;
}

TEST_F(Run, ADroppedStreamIsReconnectedAsOftenAsAskedThenLost) {
  write_video(dir / "full.avi", 40);
  const std::string half = first_half_of(dir / "full.avi");
  // Every connection drops halfway; the third is the last the server takes.
  const DroppingHttpServer server(half, 3);
  const auto r = run_aquavis("run http://127.0.0.1:" + std::to_string(server.port()) + "/live.avi --backend cpu -q --open-timeout 5 " +
                             "--read-timeout 5 --reconnect 2 --reconnect-delay 0.1 --json " + (dir / "run.jsonl").string());
  EXPECT_EQ(r.code, 6) << r.output;
  EXPECT_TRUE(contains(r.output, "reconnecting (1 of 2)")) << r.output;
  EXPECT_TRUE(contains(r.output, "reconnected 2 times")) << r.output;
  // Three connections of the same half video, numbered on from one connection to the next, with t
  // increasing across the gaps.
  const auto lines = json_lines(dir / "run.jsonl");
  EXPECT_GT(lines.size(), 30u) << r.output;
  EXPECT_LT(lines.size(), 120u) << r.output;
  double last_t = -1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"].get<int>(), lines[0]["frame"].get<int>() + int(i)) << lines[i];
    EXPECT_GT(lines[i]["t"].get<double>(), last_t) << lines[i];
    last_t = lines[i]["t"].get<double>();
  }
}

TEST_F(Run, CtrlCEndsCleanlyWithTheSummaryAndCompleteJsonLines) {
  const fs::path json = dir / "run.jsonl", log = dir / "out.txt";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the child: a long synthetic input
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(AQUAVIS_EXE, AQUAVIS_EXE, "run", "--frames", "100000", "--backend", "cpu", "-q", "--json", json.c_str(), nullptr);
    ::_exit(127);
  }
  auto lines_written = [&] {
    std::ifstream in(json);
    return std::count(std::istreambuf_iterator<char>(in), {}, '\n');
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines_written() < 5 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(lines_written(), 5) << "the run did not start";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::ifstream in(log);
  const std::string output((std::istreambuf_iterator<char>(in)), {});
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << ": " << output;
  EXPECT_EQ(WEXITSTATUS(status), 130) << output;
  EXPECT_TRUE(contains(output, "ended: interrupted by SIGINT (Ctrl-C)")) << output;
  EXPECT_TRUE(contains(output, "total ms p50")) << output;
  const auto lines = json_lines(json);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_LT(lines.size(), 100000u);
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i]["frame"], int(i + 1));
  EXPECT_TRUE(contains(output, "run: " + std::to_string(lines.size()) + " frames on")) << "the summary counts every line written";
}

TEST_F(Run, TheProgressLineShowsFramesEtaAndMode) {
  write_folder(dir / "seq", 1, 8, 80, 60);
  const auto r = run_aquavis("run " + (dir / "seq").string() + " --backend cpu");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "frames 8/8")) << r.output;
  EXPECT_TRUE(contains(r.output, "ETA")) << r.output;
  EXPECT_TRUE(contains(r.output, "mode detect")) << r.output;
  const auto quiet = run_aquavis("run " + (dir / "seq").string() + " --backend cpu -q");
  EXPECT_FALSE(contains(quiet.output, "frames 8/8")) << quiet.output;
}

}  // namespace
