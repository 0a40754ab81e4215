// Embeds the detect-then-track pipeline in a vehicle's own loop: frames in (here the built-in synthetic
// scene), mode, track box and steering command out. Build against an installed aquavis with
// find_package(aquavis) (see CMakeLists.txt next to this file).
#include <cstdio>

#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"

int main() {
  aquavis::DefaultDevice chosen = aquavis::open_default_device();
  std::printf("%s\n", chosen.reason.c_str());
  aquavis::Pipeline pipeline(*chosen.device, aquavis::PipelineParams{});
  const aquavis::SyntheticScene scene;
  int tracked = 0;
  for (int i = 0; i < 40; ++i) {
    const aquavis::PipelineFrame r = pipeline.process(scene.frame(i).view(), i / scene.params().fps);
    if (!r.guidance) continue;  // still looking (detect mode), or the track is lost
    ++tracked;
    if (i % 10 == 9)
      std::printf("frame %d: %s box %.0f,%.0f,%.0f,%.0f -> %s\n", i + 1, std::string(to_string(r.track->state)).c_str(), r.track->box.x,
                  r.track->box.y, r.track->box.w, r.track->box.h, std::string(to_string(r.guidance->command)).c_str());
  }
  std::printf("tracked on %d of 40 frames\n", tracked);
  return tracked > 0 ? 0 : 1;
}
