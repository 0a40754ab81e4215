// Issue 16's acceptance on shared/data/detection ($AQUAVIS_DATA; skipped when unset), through the command a
// user runs: on the validation split, with the defaults chosen on the tuning split, aquavis's mean F is at
// least the best of OpenCV's MOG2 and KNN; and every backend writes the same masks (the JSON's digests).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "support/backends.hpp"

namespace fs = std::filesystem;

namespace {

class EvalDetectData : public aquavis::test::ScratchDir {
 protected:
  void SetUp() override {
    ScratchDir::SetUp();
    const char* root = std::getenv("AQUAVIS_DATA");
    if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
    data = fs::path(root) / "detection";
  }
  // The folders of `names` under detection/ (highway_dev) or detection/more/.
  std::string folders(const std::vector<std::string>& names) const {
    std::string s;
    for (const auto& n : names) {
      const fs::path p = fs::exists(data / n) ? data / n : data / "more" / n;
      s.append(1, ' ').append(p.string());
    }
    return s;
  }
  nlohmann::json eval(const std::string& args) {
    const fs::path json = dir / "scores.json";
    const auto r = aquavis::test::run_aquavis("eval detect " + args + " -q --json " + json.string());
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(json);
    return nlohmann::json::parse(in);
  }
  static double mean_f(const nlohmann::json& j, const std::string& over, const std::string& method) {
    for (const auto& m : j["means"])
      if (m["over"] == over) return m["methods"][method]["f"].get<double>();
    ADD_FAILURE() << "no mean over " << over;
    return 0;
  }
  fs::path data;
};

TEST_F(EvalDetectData, OnTheValidationSplitTheDefaultsBeatMog2AndKnn) {
  std::string all = folders({"highway_dev"});
  for (const auto& e : fs::directory_iterator(data / "more")) all.append(1, ' ').append(e.path().string());
  const auto j = eval(all + " --split validation --anchors --backend cpu");
  ASSERT_EQ(j["sequences"].size(), 9u);
  const double ours = mean_f(j, "validation split", "aquavis gmm"), mog2 = mean_f(j, "validation split", "MOG2"),
               knn = mean_f(j, "validation split", "KNN");
  std::cout << "validation mean F: aquavis " << ours << ", MOG2 " << mog2 << ", KNN " << knn << "\n";
  EXPECT_GE(ours, std::max(mog2, knn));
}

// Three validation clips (water, a 90-frame SBI sequence, UCSD traffic) on every backend: equal masks.
TEST_F(EvalDetectData, EveryBackendWritesTheSameMasks) {
  const std::string seqs = folders({"ucsd_bottle", "sbi2015_IBMtest2", "ucsd_traffic"});
  const auto want = eval(seqs + " --backend cpu");
  for (const auto& c : aquavis::test::device_cases()) {
    if (c.backend == aquavis::Backend::cpu || !aquavis::test::backend_built(c.backend)) continue;
    const auto got = eval(seqs + " --backend " + std::string(aquavis::to_string(c.backend)) + " --device " + std::to_string(c.index));
    ASSERT_EQ(got["sequences"].size(), want["sequences"].size());
    for (std::size_t i = 0; i < want["sequences"].size(); ++i)
      EXPECT_EQ(got["sequences"][i]["mask_digest"], want["sequences"][i]["mask_digest"])
          << want["sequences"][i]["name"] << " on " << aquavis::to_string(c.backend);
  }
}

}  // namespace
