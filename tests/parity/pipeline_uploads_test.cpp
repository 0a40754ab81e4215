// Issue 6: the pipeline's stages share one device image per frame. A Device decorator counts every
// upload and download that goes through the Device interface while the pipeline runs the synthetic
// scene through detect mode into track mode: each frame is uploaded exactly once, and the enhanced
// frame comes back only when the caller asks for it (last_enhanced) or the tracker reads host pixels
// (siam, on the frames it runs).
#include <gtest/gtest.h>

#include <string>

#include "aquavis/enhancer.hpp"
#include "aquavis/error.hpp"
#include "aquavis/op_table.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

struct TransferCounts {
  int image_uploads = 0;
  int image_downloads = 0;
  int frame_downloads = 0;  // image downloads of a frame-sized image (the others are the detector's masks)
  int tensor_uploads = 0, tensor_downloads = 0;
};

// Counts the transfers and forwards them to `inner`; the images, streams and ops are the inner device's
// own (backend_device() hands the op makers the inner device).
class CountingDevice final : public Device {
 public:
  CountingDevice(Device& inner, const ImageDesc& frame) : inner_(inner), frame_(frame) {}
  TransferCounts counts;

  const DeviceInfo& info() const override { return inner_.info(); }
  std::unique_ptr<Stream> create_stream() override { return inner_.create_stream(); }
  const OpTable& op_table() const override { return inner_.op_table(); }
  Device& backend_device() override { return inner_; }

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override { return inner_.create_image(desc); }
  void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) override {
    ++counts.image_uploads;
    inner_.upload(stream, src, dst);
  }
  void record_download(Stream& stream, const DeviceImage& src, ImageView dst) override {
    ++counts.image_downloads;
    if (src.desc() == frame_) ++counts.frame_downloads;
    inner_.download(stream, src, dst);
  }
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override { return inner_.create_tensor(shape); }
  void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) override {
    ++counts.tensor_uploads;
    inner_.upload_tensor(stream, src, dst);
  }
  void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) override {
    ++counts.tensor_downloads;
    inner_.download_tensor(stream, src, dst);
  }

 private:
  Device& inner_;
  ImageDesc frame_;
};

struct StageSetup {
  const char* name;
  bool enhance;
  TrackerKind tracker;
};
const StageSetup kSetups[] = {
    {"enhance_fct", true, TrackerKind::fct},
    {"enhance_siam", true, TrackerKind::siam},
    {"raw_fct", false, TrackerKind::fct},
    {"raw_siam", false, TrackerKind::siam},
};

class PipelineUploads : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(PipelineUploads, EachFrameIsUploadedOnceAndDownloadedOnlyWhenAsked) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const SyntheticScene scene;
  const ImageDesc frame_desc = scene.frame(0).desc;
  for (const StageSetup& setup : kSetups) {
    SCOPED_TRACE(setup.name);
    CountingDevice counting(*device, frame_desc);
    PipelineParams params;
    params.enhance = setup.enhance;
    params.tracker = setup.tracker;
    Pipeline pipeline(counting, params);
    FrameEnhancer reference(*device, params.msrcr);  // on the bare device: not counted
    int detect_frames = 0, track_frames = 0, asked = 0;
    for (int i = 0; i < 40; ++i) {
      SCOPED_TRACE("frame " + std::to_string(i));
      const HostImage frame = scene.frame(i);
      counting.counts = {};
      const PipelineFrame r = pipeline.process(frame.view(), i / 15.0);
      (r.mode == PipelineMode::track ? track_frames : detect_frames) += 1;
      const TransferCounts c = counting.counts;
      EXPECT_EQ(c.image_uploads, 1);
      // The siam tracker reads host pixels: with enhancement they come back once on each frame it runs
      // (the waking frame included); the raw frame it gets from the caller.
      const bool reads_host = setup.enhance && setup.tracker == TrackerKind::siam && r.track.has_value();
      EXPECT_EQ(c.frame_downloads, reads_host ? 1 : 0);
      EXPECT_EQ(c.image_downloads, c.frame_downloads + (r.detected ? 1 : 0)) << "besides the frame, only the detector's mask";
      if (setup.tracker == TrackerKind::fct) {
        EXPECT_EQ(c.tensor_uploads + c.tensor_downloads, 0);
      }
      if (i % 7 == 3) {  // the caller asks for the enhanced frame: downloaded once, on this call
        ++asked;
        const HostImage& got = pipeline.last_enhanced();
        EXPECT_EQ(&pipeline.last_enhanced(), &got);
        EXPECT_EQ(counting.counts.frame_downloads, setup.enhance && !reads_host ? 1 : c.frame_downloads);
        EXPECT_EQ(counting.counts.image_uploads, 1);
        if (setup.enhance) {
          ASSERT_EQ(got.desc, frame_desc);
          EXPECT_EQ(got.bytes, reference.enhance(frame.view()).bytes) << "the enhanced frame the stages saw";
        } else {
          EXPECT_TRUE(got.bytes.empty());
        }
      }
    }
    EXPECT_GT(asked, 0);
    EXPECT_GT(detect_frames, 0);
    EXPECT_GT(track_frames, 10) << "the pipeline should wake on the fish and track it";
  }
}

// The device-frame entry points give what the host-frame ones give (the siam tracker downloading the
// frame itself when it gets no host pixels), and a device image of another desc is a clear error.
TEST_P(PipelineUploads, DeviceFramesGiveTheHostFramesResults) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const SyntheticScene scene;
  const ImageDesc desc = scene.frame(0).desc;
  auto image = device->create_image(desc);
  auto stream = device->create_stream();
  Detector host_detector(*device, DetectorParams{}), device_detector(*device, DetectorParams{});
  // Device time: OpenCL profiling events, Vulkan timestamps where the queue has them, none on the CPU.
  const DeviceInfo& info = device->info();
  const bool has_timings = info.backend == Backend::opencl || (info.backend == Backend::vulkan && info.timestamp_period_ns > 0);
  for (TrackerKind kind : {TrackerKind::fct, TrackerKind::siam}) {
    PipelineParams params;
    params.tracker = kind;
    auto host_tracker = make_tracker(*device, params), device_tracker = make_tracker(*device, params);
    for (int i = 0; i < 12; ++i) {
      SCOPED_TRACE("frame " + std::to_string(i));
      const HostImage frame = scene.frame(i);
      device->upload(*stream, frame.view(), *image);
      stream->finish();
      if (kind == TrackerKind::fct) {
        const Detection want = host_detector.detect(frame.view()), got = device_detector.detect(*image);
        ASSERT_EQ(got.regions.size(), want.regions.size());
        for (std::size_t r = 0; r < got.regions.size(); ++r) EXPECT_EQ(got.regions[r].box, want.regions[r].box);
        EXPECT_EQ(got.mask.bytes, want.mask.bytes);
      }
      const TrackerFrame on_device(*image);
      const TrackResult want = i == 0 ? host_tracker->init(frame.view(), scene.target_box(0)) : host_tracker->update(frame.view());
      const TrackResult got = i == 0 ? device_tracker->init(on_device, scene.target_box(0)) : device_tracker->update(on_device);
      EXPECT_EQ(got.box, want.box);
      EXPECT_EQ(got.state, want.state);
      EXPECT_EQ(got.score, want.score);
      EXPECT_EQ(device_tracker->last_timings().empty(), !has_timings);
    }
    auto other = device->create_image(ImageDesc{desc.width / 2, desc.height / 2, desc.channels, PixelFormat::u8});
    try {
      device_tracker->update(TrackerFrame(*other));
      ADD_FAILURE() << "a frame of another size was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    }
    HostImage small(other->desc());
    EXPECT_THROW(device_tracker->update(TrackerFrame(*image, small.view())), Error) << "host pixels of another desc";
  }
  EXPECT_EQ(device_detector.last_timings().empty(), !has_timings);
  auto other = device->create_image(ImageDesc{desc.width, desc.height, 1, PixelFormat::u8});
  try {
    device_detector.detect(*other);
    ADD_FAILURE() << "a frame of another desc was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find(to_string(other->desc())), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(to_string(desc)), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(AllDevices, PipelineUploads, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
