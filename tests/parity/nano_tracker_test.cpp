// The nano tracker (NanoTrack v2 through OpenCV DNN): the shipped model loads and follows the fish of the
// synthetic scene; a folder with the published (unprepared) files is prepared and gives the same boxes;
// missing and corrupt model folders and bad parameters are clear errors.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "aquavis/error.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "aquavis/tracker.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

// Mean IoU with the fish over the 150 frames of the default scene (320 x 240, figure-of-eight).
double mean_iou(const NanoParams& params, std::vector<Box>* boxes = nullptr, double* update_ms = nullptr) {
  auto device = open_device(Backend::cpu, 0);
  auto tracker = make_nano_tracker(*device, params);
  const SyntheticScene scene;
  double sum = 0, ms = 0;
  const int n = scene.params().frames;
  for (int t = 0; t < n; ++t) {
    const HostImage frame = scene.frame(t);
    const auto t0 = std::chrono::steady_clock::now();
    const TrackResult r = t == 0 ? tracker->init(frame.view(), scene.target_box(0)) : tracker->update(frame.view());
    if (t > 0) ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(r.box.x, 0);
    EXPECT_GE(r.box.y, 0);
    EXPECT_LE(r.box.x + r.box.w, scene.params().width + 1e-9);
    EXPECT_LE(r.box.y + r.box.h, scene.params().height + 1e-9);
    if (boxes) boxes->push_back(r.box);
    if (t > 0) sum += iou(r.box, scene.target_box(t));
  }
  if (update_ms) *update_ms = ms / (n - 1);
  return sum / (n - 1);
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("aquavis-nano-test-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

template <class F>
Error error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no Error thrown";
  return Error(ErrorKind::device, "");
}

TEST(NanoTracker, TheShippedModelFollowsTheSyntheticFish) {
  std::vector<Box> boxes;
  double ms = 0;
  const double m = mean_iou(NanoParams{}, &boxes, &ms);
  std::cout << "nano tracker, synthetic scene (320 x 240): mean IoU " << m << ", " << ms << " ms per update\n";
  RecordProperty("nano_synthetic_mean_iou", std::to_string(m));
  EXPECT_GT(m, MEAN_IOU_FLOOR);
}

TEST(NanoTracker, DeviceFramesWithoutHostPixelsGiveTheSameBoxes) {
  auto device = open_device(Backend::cpu, 0);
  auto a = make_nano_tracker(*device, NanoParams{}), b = make_nano_tracker(*device, NanoParams{});
  const SyntheticScene scene;
  auto image = device->create_image(scene.frame(0).desc);
  auto stream = device->create_stream();
  for (int t = 0; t < 8; ++t) {
    const HostImage frame = scene.frame(t);
    device->upload(*stream, frame.view(), *image);
    stream->finish();
    const TrackResult ra = t == 0 ? a->init(frame.view(), scene.target_box(0)) : a->update(frame.view());
    const TrackResult rb = t == 0 ? b->init(TrackerFrame(*image), scene.target_box(0)) : b->update(TrackerFrame(*image));
    EXPECT_EQ(ra.box, rb.box) << "frame " << t;
    EXPECT_EQ(ra.score, rb.score) << "frame " << t;
  }
}

// The published files, as the shared models folder holds them: the head needs the graph fix, which the
// loader runs (python3-onnx); the prepared head is the one the build embeds, so the boxes are the same.
TEST(NanoTracker, AFolderWithThePublishedFilesIsPreparedAndTracksTheSame) {
  const fs::path dir = scratch("published");
  for (const char* f : {"nanotrack_backbone_sim.onnx", "nanotrack_head_sim.onnx"})
    fs::copy_file(fs::path(AQUAVIS_NANO_MODEL_DIR) / f, dir / f);
  NanoParams p;
  p.model = dir.string();
  std::vector<Box> shipped, loaded;
  mean_iou(NanoParams{}, &shipped);
  mean_iou(p, &loaded);
  EXPECT_EQ(shipped, loaded);
  fs::remove_all(dir);
}

TEST(NanoTracker, MissingAndCorruptModelFoldersAreClearErrors) {
  auto device = open_device(Backend::cpu, 0);
  NanoParams p;
  p.model = "/nonexistent/nano-model";
  Error e = error_of([&] { make_nano_tracker(*device, p); });
  EXPECT_EQ(e.kind(), ErrorKind::io);
  EXPECT_NE(std::string(e.what()).find("/nonexistent/nano-model"), std::string::npos) << e.what();

  const fs::path empty = scratch("empty");
  p.model = empty.string();
  e = error_of([&] { make_nano_tracker(*device, p); });
  EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
  EXPECT_NE(std::string(e.what()).find("nanotrack_backbone"), std::string::npos) << e.what();

  const fs::path corrupt = scratch("corrupt");
  fs::copy_file(fs::path(AQUAVIS_NANO_MODEL_DIR) / "nanotrack_backbone_sim.onnx", corrupt / "nanotrack_backbone_sim.onnx");
  std::ofstream(corrupt / "nanotrack_head_sim.onnx") << "not a model";
  p.model = corrupt.string();
  e = error_of([&] { make_nano_tracker(*device, p); });
  EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
  EXPECT_NE(std::string(e.what()).find((corrupt / "nanotrack_head_sim.onnx").string()), std::string::npos) << e.what();

  // Two backbones swapped in for the head: loads, but does not take the head's inputs.
  fs::copy_file(corrupt / "nanotrack_backbone_sim.onnx", corrupt / "nanotrack_head_sim.onnx", fs::copy_options::overwrite_existing);
  e = error_of([&] { make_nano_tracker(*device, p); });
  EXPECT_EQ(e.kind(), ErrorKind::invalid_argument) << e.what();
  fs::remove_all(empty);
  fs::remove_all(corrupt);
}

TEST(NanoTracker, ParametersAreValidated) {
  EXPECT_NO_THROW(validate(NanoParams{}));
  auto bad = [](auto set, const char* name) {
    NanoParams p;
    set(p);
    const Error e = error_of([&] { validate(p); });
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  };
  bad([](NanoParams& p) { p.window_influence = 1.5; }, "window_influence");
  bad([](NanoParams& p) { p.penalty_k = -1; }, "penalty_k");
  bad([](NanoParams& p) { p.size_rate = 2; }, "size_rate");
  bad([](NanoParams& p) { p.context = -0.1; }, "context");
  bad([](NanoParams& p) { p.min_size = 0; }, "min_size");
  bad([](NanoParams& p) { p.min_score = 1.5; }, "min_score");
  bad([](NanoParams& p) { p.max_predicted = -1; }, "max_predicted");
  auto device = open_device(Backend::cpu, 0);
  NanoParams p;
  p.window_influence = -1;
  EXPECT_THROW(make_nano_tracker(*device, p), Error);
}

TEST(NanoTracker, BadInitialBoxesAndUpdatesBeforeInitAreClearErrors) {
  auto device = open_device(Backend::cpu, 0);
  auto tracker = make_nano_tracker(*device, NanoParams{});
  const HostImage frame = SyntheticScene().frame(0);
  EXPECT_THROW(tracker->update(frame.view()), Error);
  EXPECT_THROW(tracker->init(frame.view(), Box{0, 0, 0, 10}), Error);
  EXPECT_THROW(tracker->init(frame.view(), Box{1000, 1000, 10, 10}), Error);
}

}  // namespace
