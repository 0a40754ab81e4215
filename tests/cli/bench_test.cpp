// `aquavis bench` end to end at a small size: every stage on every backend of this machine beside its
// OpenCV anchors, the JSON's fields and machine record, the markdown and the plot, the setup probe's
// cold and warm times, and bad options. Small and short (2 timed frames a row) so that it runs in seconds.
#include <gtest/gtest.h>

#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "aquavis/device.hpp"
#include "cli/command.hpp"
#include "support/backends.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// `aquavis bench ARGS`, its exit code and output.
aquavis::test::CommandResult run(const std::string& args) { return aquavis::test::run_aquavis("bench " + args); }

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// The backends this machine must show rows for: those with devices, and those CI requires.
std::vector<std::string> expected_backends() {
  std::vector<std::string> out;
  for (aquavis::Backend b : {aquavis::Backend::cpu, aquavis::Backend::vulkan, aquavis::Backend::opencl}) {
    bool has = false;
    try {
      has = !aquavis::enumerate_devices(b).empty();
    } catch (const std::exception&) {
    }
    if (has || aquavis::test::backend_required(b)) out.emplace_back(aquavis::to_string(b));
  }
  return out;
}

class Bench : public testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aquavis_bench_" + std::to_string(::getpid()) + "_" +
                                       testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

// 160x120: the smallest size at which the pipeline's idle detector finds the scene's fish (at 80x60 the
// opening at half resolution erases it) and OpenCV's TrackerMIL runs.
constexpr const char* kQuick = "--sizes 160x120 --min-seconds 0 --min-frames 2 --warmup 0";

TEST_F(Bench, EveryStageOnEveryBackendBesideItsAnchorsWithTheMachineRecord) {
  const auto r = run(std::string(kQuick) + " --no-setup-probes --json " + (dir / "b.json").string() + " --markdown " +
                     (dir / "b.md").string() + " --plot " + (dir / "b.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(r.output.find("vulkan validation:"), std::string::npos) << r.output;
  // Without the OpenCL backend (AQUAVIS_WITH_OPENCL=OFF) the bench has no OpenCL device to point OpenCV's
  // OpenCL anchor at: its rows are the only ones that may be skipped then.
  std::string rows = r.output;
  if (!aquavis::test::backend_built(aquavis::Backend::opencl)) {
    std::istringstream lines(r.output);
    rows.clear();
    for (std::string line; std::getline(lines, line);)
      if (line.find("opencv_mog2_ocl") == std::string::npos) rows += line + "\n";
  }
  EXPECT_EQ(rows.find("skipped"), std::string::npos) << "no row may be skipped here:\n" << r.output;
  const json j = read_json(dir / "b.json");

  const json& m = j.at("machine");
  EXPECT_FALSE(m.at("cpu_model").get<std::string>().empty());
  EXPECT_GT(m.at("cores").get<int>(), 0);
  EXPECT_GT(m.at("memory_bytes").get<std::uint64_t>(), 0u);
  for (const char* key : {"os", "kernel", "compiler", "opencv_version", "aquavis_commit"})
    EXPECT_FALSE(m.at(key).get<std::string>().empty()) << key;
  // ctest sets AQUAVIS_VULKAN_VALIDATION for every test (1; 0 in sanitized builds): the record names what
  // steers the drivers.
  const char* validation = std::getenv("AQUAVIS_VULKAN_VALIDATION");
  ASSERT_NE(validation, nullptr);
  EXPECT_EQ(m.at("environment").value("AQUAVIS_VULKAN_VALIDATION", ""), validation) << m.at("environment").dump();
  EXPECT_GE(j.at("settings").at("load_at_start").get<double>(), 0);
  std::set<std::string> machine_backends;
  for (const auto& d : m.at("devices")) {
    machine_backends.insert(d.at("backend").get<std::string>());
    EXPECT_FALSE(d.at("name").get<std::string>().empty());
    EXPECT_FALSE(d.at("driver").get<std::string>().empty());
    EXPECT_TRUE(d.at("software").is_boolean());
  }
  const auto backends = expected_backends();
  for (const auto& b : backends) EXPECT_TRUE(machine_backends.count(b)) << "machine record lacks " << b;

  // stage -> variants; stage -> anchors; the impl of a backend's rows.
  const std::vector<std::pair<std::string, std::vector<std::string>>> stages{
      {"enhance", {""}}, {"gmm", {"grey", "colour"}}, {"detect", {"grey", "colour"}}, {"track", {"grey"}},
      {"xcorr", {"depthwise_256ch_5x5", "upchannel_2k_256ch_4x4", "upchannel_4k_256ch_4x4", "siam_tracker_12ch_30x16x16"}},
      {"pipeline", {"enhance+detect", "enhance+track"}}, {"stereo", {"64d", "128d"}}};
  const std::map<std::string, std::vector<std::string>> anchors{
      {"enhance", {"opencv_gaussianblur_msrcr"}},
      {"gmm", {"opencv_bgsegm_mog", "opencv_mog2"}},
      {"detect", {"opencv_bgsegm_mog", "opencv_mog2"}},
      {"track", {"opencv_mil", "opencv_kcf", "opencv_csrt"}},
      {"xcorr", {"opencv_matchtemplate", "opencv_filter2d"}},
      {"pipeline", {"opencv_pipeline"}},
      {"stereo", {"opencv_sgbm_3way", "opencv_sgbm", "opencv_sgbm_hh4", "opencv_bm"}}};
  auto find = [&](const std::string& stage, const std::string& variant, const std::string& impl) -> const json* {
    for (const auto& row : j.at("results"))
      if (row.at("stage") == stage && row.at("variant") == variant && row.at("impl") == impl) return &row;
    return nullptr;
  };
  for (const auto& [stage, variants] : stages)
    for (const auto& variant : variants) {
      std::vector<std::string> impls = anchors.at(stage);
      for (const auto& b : backends) {
        impls.push_back(stage == "track" ? b + "_fct" : b);
        if (stage == "track") impls.push_back(b + "_siam");
#ifdef AQUAVIS_WITH_DNN
        if (stage == "track") impls.push_back(b + "_nano");
#endif
      }
      if (std::count(backends.begin(), backends.end(), "opencl") && (stage == "gmm" || stage == "detect"))
        impls.emplace_back("opencv_mog2_ocl");
      for (const auto& impl : impls) {
        const json* row = find(stage, variant, impl);
        ASSERT_TRUE(row) << "no row " << stage << " " << variant << " " << impl;
        if (stage != "xcorr" && stage != "stereo") {  // fixed shapes: xcorr's rows carry the search map's size, stereo's its pair's
          EXPECT_EQ(row->at("width"), 160);
          EXPECT_EQ(row->at("height"), 120);
        }
        EXPECT_GE(row->at("frames").get<int>(), 2);
        const double median = row->at("median_ms"), p95 = row->at("p95_ms"), p99 = row->at("p99_ms");
        EXPECT_GT(median, 0) << stage << " " << impl;
        EXPECT_GE(p95, median) << stage << " " << impl;
        EXPECT_GE(p99, p95) << stage << " " << impl;
        EXPECT_NEAR(row->at("fps").get<double>(), 1000.0 / median, 1e-6 * 1000.0 / median);
        EXPECT_GT(row->at("ratio_to_anchor").get<double>(), 0) << stage << " " << impl;
        EXPECT_GT(row->at("setup_ms").get<double>(), 0);
        // The nano tracker's networks run on the host CPU whatever its device, and it is given host frames:
        // no device times on any backend.
        const bool gpu_api = (impl.starts_with("vulkan") || impl.starts_with("opencl")) && !impl.ends_with("_nano");
        // Every stage reports device, upload and download times on the GPU APIs: from its own stream, or
        // (detect, track, pipeline) from the classes' last_timings(); the CPU backend and anchors none.
        for (const char* key : {"device_ms", "upload_ms", "download_ms"}) {
          if (gpu_api) {
            EXPECT_TRUE(row->at(key).is_number()) << stage << " " << impl << " " << key;
          } else {
            EXPECT_TRUE(row->at(key).is_null()) << stage << " " << impl << " " << key;
          }
        }
        if (stage == "pipeline" && !impl.starts_with("opencv")) {
          EXPECT_FALSE(row->at("steps").empty()) << impl;
        }
      }
    }
  EXPECT_EQ(j.at("targets").size(), 13u);  // bench/targets.cpp
  // The stereo stage's sizes are fixed (450x375, 640x480), so its targets are measured wherever their
  // backends are built; no other target is at 160x120.
  const bool opencl_built = std::count(backends.begin(), backends.end(), "opencl") > 0;
  for (const auto& t : j.at("targets")) {
    const std::string text = t.dump();
    const bool measured = text.find("stereo") != std::string::npos && (opencl_built || text.find("OpenCL") == std::string::npos);
    EXPECT_EQ(t.at("met").is_null(), !measured) << text;
  }
  EXPECT_TRUE(j.at("setup").empty());

  std::ifstream md(dir / "b.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| stage | impl | device |"), std::string::npos);
  EXPECT_NE(text.find("| pipeline | cpu |"), std::string::npos);
  const cv::Mat plot = cv::imread((dir / "b.png").string());
  ASSERT_FALSE(plot.empty());
  EXPECT_GE(plot.cols, 1200);
  EXPECT_GE(plot.rows, 1200);  // 8 panels of stages and variants
}

TEST_F(Bench, SetupProbeReportsColdAndWarmCreationApart) {
  const auto backends = expected_backends();
  const bool vulkan = std::count(backends.begin(), backends.end(), "vulkan") > 0;
  const std::string backend = vulkan ? "vulkan" : "opencl";
  if (!std::count(backends.begin(), backends.end(), backend)) GTEST_SKIP() << "no Vulkan or OpenCL device";
  // lavapipe builds its pipelines in about a second; PoCL compiles for ~15 s when cold.
  const auto r = run(std::string(kQuick) + " --stages track --no-anchors --backends " + backend + " --json " +
                     (dir / "p.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const json j = read_json(dir / "p.json");
  ASSERT_FALSE(j.at("setup").empty()) << r.output;
  for (const auto& s : j.at("setup")) {
    EXPECT_EQ(s.at("stage"), "track");
    EXPECT_EQ(s.at("impl"), backend);
    EXPECT_EQ(s.at("error"), "") << s.dump();
    EXPECT_GT(s.at("cold").at("setup_ms").get<double>(), 0);
    EXPECT_GT(s.at("warm").at("setup_ms").get<double>(), 0);
    EXPECT_GT(s.at("cold").at("open_ms").get<double>(), 0);
  }
  EXPECT_NE(r.output.find("cold setup ms"), std::string::npos) << r.output;
}

TEST_F(Bench, BadOptionsAreUsageErrorsThatNameWhatIsWrong) {
  auto r = run("--stages enhance,nonsense");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("unknown stage 'nonsense'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pipeline"), std::string::npos) << "the known stages are listed: " << r.output;
  r = run("--sizes 320by240");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("320by240"), std::string::npos) << r.output;
  r = run("--backends metal");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run("--min-frames 5 --max-frames 2");
  EXPECT_EQ(r.code, 2) << r.output;
  r = run("--stages enhance --backends cpu --sizes 32x24 --min-seconds 0 --min-frames 1 --no-setup-probes --plot " +
          (dir / "missing" / "p.png").string());
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("cannot write"), std::string::npos) << r.output;
}

}  // namespace
