// `aquavis run` on a live network stream that dies (issue 18, "Live-stream loss"): a real FFmpeg process
// serves an MJPEG stream over HTTP on 127.0.0.1 (ffmpeg -listen 1, multipart JPEG, 15 fps, as an IP camera
// does), and the test kills it with SIGKILL mid-run. Without --reconnect the run ends with exit 6 (input
// lost) after its summary; with --reconnect and the server started again it reconnects and goes on. In
// both cases the JSON lines written before stay whole and numbered in order.
//
// FFmpeg is a test dependency (scripts/install-deps.sh). Without it the tests skip visibly, and fail
// where AQUAVIS_REQUIRE_BACKENDS is set (CI), like a required backend that is missing.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "command.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr const char* kFfmpeg = "/usr/bin/ffmpeg";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A TCP port nothing listens on now (the kernel's choice; free again once this socket closes).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

// Starts `argv` with stdout and stderr into `log`; returns its pid.
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

// An FFmpeg MJPEG-over-HTTP server on 127.0.0.1:port (one client, as -listen 1 serves).
pid_t start_stream_server(int port, const fs::path& log) {
  return spawn({kFfmpeg, "-hide_banner", "-loglevel", "error", "-re", "-f", "lavfi", "-i", "testsrc=size=160x120:rate=15", "-f", "mpjpeg",
                "-listen", "1", "http://127.0.0.1:" + std::to_string(port) + "/"},
               log);
}

std::size_t lines_in(const fs::path& p) {
  std::ifstream in(p);
  return std::size_t(std::count(std::istreambuf_iterator<char>(in), {}, '\n'));
}

bool wait_for_lines(const fs::path& p, std::size_t n, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (lines_in(p) < n && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  return lines_in(p) >= n;
}

// The exit status of `pid` (128 + signal when killed), or -1 if it did not end within `timeout` (then
// it is killed).
int wait_exit(pid_t pid, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(20ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// Every line parses, frames count up from 1, and the file ends with a newline (no half line).
void expect_whole_json_lines(const fs::path& p) {
  const std::string text = read_text(p);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "a half-written last line";
  std::size_t start = 0;
  int frame = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(line)) << line;
    EXPECT_EQ(j["frame"].get<int>(), ++frame) << line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

class LiveStream : public aquavis::test::ScratchDir {
 protected:
  void SetUp() override {
    ScratchDir::SetUp();
    if (::access(kFfmpeg, X_OK) == 0) return;
    if (std::getenv("AQUAVIS_REQUIRE_BACKENDS"))
      FAIL() << kFfmpeg << " is required (AQUAVIS_REQUIRE_BACKENDS is set): apt-get install ffmpeg (scripts/install-deps.sh)";
    GTEST_SKIP() << kFfmpeg << " is not installed (scripts/install-deps.sh installs it)";
  }
  void TearDown() override {
    for (pid_t pid : servers) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    ScratchDir::TearDown();
  }
  pid_t serve(int port) {
    const pid_t pid = start_stream_server(port, dir / "ffmpeg.log");
    servers.push_back(pid);
    return pid;
  }
  void kill_server(pid_t pid) {
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    ::waitpid(pid, nullptr, 0);
    std::erase(servers, pid);
  }
  pid_t run_aquavis_on(int port, const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {AQUAVIS_EXE, "run", "http://127.0.0.1:" + std::to_string(port) + "/", "--backend", "cpu", "-q",
                                     "--open-timeout", "10", "--read-timeout", "3", "--json", (dir / "run.jsonl").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return spawn(argv, dir / "aquavis.log");
  }
  std::vector<pid_t> servers;
};

TEST_F(LiveStream, AStreamWhoseServerIsKilledMidRunIsALostInput) {
  const int port = free_port();
  const pid_t server = serve(port);
  std::this_thread::sleep_for(300ms);  // listening
  const pid_t run = run_aquavis_on(port, {});
  ASSERT_TRUE(wait_for_lines(dir / "run.jsonl", 10, 60s)) << read_text(dir / "aquavis.log") << read_text(dir / "ffmpeg.log");
  kill_server(server);
  const int code = wait_exit(run, 60s);
  const std::string log = read_text(dir / "aquavis.log");
  EXPECT_EQ(code, 6) << log;
  EXPECT_TRUE(contains(log, "input lost")) << log;
  EXPECT_TRUE(contains(log, "ended: input lost")) << "the summary: " << log;
  expect_whole_json_lines(dir / "run.jsonl");
  EXPECT_GE(lines_in(dir / "run.jsonl"), 10u);
}

TEST_F(LiveStream, WithReconnectARestartedServerIsReconnectedAndTheRunGoesOn) {
  const int port = free_port();
  pid_t server = serve(port);
  std::this_thread::sleep_for(300ms);
  const pid_t run = run_aquavis_on(port, {"--reconnect", "20", "--reconnect-delay", "0.25"});
  ASSERT_TRUE(wait_for_lines(dir / "run.jsonl", 10, 60s)) << read_text(dir / "aquavis.log") << read_text(dir / "ffmpeg.log");
  kill_server(server);
  const std::size_t at_kill = lines_in(dir / "run.jsonl");
  server = serve(port);  // the camera comes back on the same address
  const bool resumed = wait_for_lines(dir / "run.jsonl", at_kill + 10, 60s);
  kill_server(server);  // and now for good: the reconnects run out
  const int code = wait_exit(run, 60s);
  const std::string log = read_text(dir / "aquavis.log");
  ASSERT_TRUE(resumed) << "no frames after the server came back: " << log << read_text(dir / "ffmpeg.log");
  EXPECT_EQ(code, 6) << log;
  EXPECT_TRUE(contains(log, "reconnecting (1 of 20)")) << log;
  EXPECT_TRUE(contains(log, "reconnected")) << log;
  expect_whole_json_lines(dir / "run.jsonl");
}

}  // namespace
