// The rectification families on the CPU backend: Remap and Debayer run the reference's row functions
// (reference/remap.cpp, reference/debayer.cpp), the rows split into bands over the device's threads.
// Each output row depends only on the input, so any split gives the reference's bytes.
#include <algorithm>

#include "aquavis/ops/debayer.hpp"
#include "aquavis/ops/remap.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {
namespace {

// Bands of at least 16 rows, about four per thread so that a parked thread holds up little.
template <class Rows>
void run_row_bands(Arena& arena, int height, const Rows& rows) {
  const int bands = std::clamp(height / 16, 1, 4 * arena.threads());
  run_tasks(arena, bands, [&](int band) {
    rows(int(std::int64_t(height) * band / bands), int(std::int64_t(height) * (band + 1) / bands));
  });
}

class CpuRemap final : public Remap {
 public:
  CpuRemap(CpuDevice& device, const Spec& spec) : Remap(spec), arena_(device.arena()), maps_(spec.maps) {}

 protected:
  void record(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    const ConstImageView in = as_cpu(src).pixels.view();
    const ImageView out = as_cpu(dst).pixels.view();
    run_row_bands(arena_, output_desc().height,
                  [&](int first, int end) { reference::remap_bilinear_rows(in, maps_, out, first, end); });
  }

 private:
  Arena& arena_;
  reference::RemapMaps maps_;
};

class CpuDebayer final : public Debayer {
 public:
  CpuDebayer(CpuDevice& device, const Spec& spec) : Debayer(spec), arena_(device.arena()) {}

 protected:
  void record(Stream&, const DeviceImage& src, DeviceImage& dst) override {
    const ConstImageView in = as_cpu(src).pixels.view();
    const ImageView out = as_cpu(dst).pixels.view();
    run_row_bands(arena_, output_desc().height,
                  [&](int first, int end) { reference::debayer_bilinear_rows(in, pattern(), out, first, end); });
  }

 private:
  Arena& arena_;
};

}  // namespace

std::unique_ptr<Remap> make(CpuDevice& device, const Remap::Spec& spec) { return std::make_unique<CpuRemap>(device, spec); }
std::unique_ptr<Debayer> make(CpuDevice& device, const Debayer::Spec& spec) { return std::make_unique<CpuDebayer>(device, spec); }

}  // namespace aquavis::cpu
