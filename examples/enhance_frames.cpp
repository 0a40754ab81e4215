// Embedding aquavis: open the default device (a hardware GPU if there is one), enhance frames of the
// built-in synthetic underwater scene with MSRCR, and print what each frame cost.
#include <aquavis/device.hpp>
#include <aquavis/enhancer.hpp>
#include <aquavis/error.hpp>
#include <aquavis/synthetic_scene.hpp>
#include <chrono>
#include <iostream>

int main() {
  try {
    auto choice = aquavis::open_default_device();
    std::cout << choice.reason << "\n";
    aquavis::MsrcrParams params;  // sigmas 5, 24, 48; 1 % / 1 % colour balance
    aquavis::FrameEnhancer enhancer(*choice.device, params);
    const aquavis::SyntheticScene scene;
    for (int i = 0; i < 5; ++i) {
      const aquavis::HostImage frame = scene.frame(i);
      const auto t0 = std::chrono::steady_clock::now();
      const aquavis::HostImage enhanced = enhancer.enhance(frame.view());
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "frame " << i << ": " << aquavis::to_string(enhanced.desc) << " in " << ms << " ms\n";
    }
  } catch (const aquavis::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
