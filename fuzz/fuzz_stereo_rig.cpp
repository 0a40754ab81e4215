// Stereo rig files (aquavis stereo --rig, run --rig): read_rig through cv::FileStorage, which takes a
// path, so the input is written to tmpfs. The first byte picks the extension (.yml, .xml, .json: OpenCV
// reads by it); the rest is the file. A rig that reads must give finite rectified geometry or throw.
#include <cstdint>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/stereo_rig.hpp"
#include "scratch_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const extensions[] = {"rig.yml", "rig.xml", "rig.json", "rig.yaml"};
  const auto file = aquavis::fuzz::write_scratch(extensions[data[0] % 4], data + 1, size - 1);
  try {
    const aquavis::StereoRig rig = aquavis::read_rig(file.string());
    (void)aquavis::rectified_focal(rig);
    (void)aquavis::rectified_baseline(rig);
  } catch (const aquavis::Error&) {
  }
  return 0;
}
