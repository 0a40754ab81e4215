// Small shared helpers of the plain types: descriptions, view checks, parameter validation, errors.
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/image.hpp"
#include "aquavis/msrcr_params.hpp"
#include "msrcr_constants.h"

namespace aquavis {

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_argument: return "invalid argument";
    case ErrorKind::io: return "input/output";
    case ErrorKind::backend_unavailable: return "backend unavailable";
    case ErrorKind::device: return "device";
    case ErrorKind::timeout: return "timeout";
  }
  return "unknown";
}

std::string api_failure(const char* call, const char* code, const char* file, int line) {
  return std::string(call) + " failed: " + code + " (" + file + ":" + std::to_string(line) + ")";
}

std::string to_string(const ImageDesc& d) {
  return std::to_string(d.width) + "x" + std::to_string(d.height) + "x" + std::to_string(d.channels) +
         (d.format == PixelFormat::u8 ? " u8" : " f32");
}

void check_view(const ConstImageView& v, const char* what) {
  if (v.desc.width < 1 || v.desc.height < 1)
    throw Error(ErrorKind::invalid_argument, std::string(what) + ": zero-sized image (" + to_string(v.desc) + ")");
  if (v.desc.channels < 1 || v.desc.channels > 4)
    throw Error(ErrorKind::invalid_argument, std::string(what) + ": unsupported channel count " + std::to_string(v.desc.channels));
  if (v.data == nullptr) throw Error(ErrorKind::invalid_argument, std::string(what) + ": null pixel pointer");
  if (v.stride_bytes < v.desc.row_bytes())
    throw Error(ErrorKind::invalid_argument, std::string(what) + ": row stride " + std::to_string(v.stride_bytes) +
                                                 " is smaller than a row (" + std::to_string(v.desc.row_bytes()) + " bytes)");
}

void validate(const MsrcrParams& p) {
  auto bad = [](const std::string& m) { throw Error(ErrorKind::invalid_argument, "MSRCR: " + m); };
  if (p.sigmas.empty()) bad("at least one sigma is needed");
  if (p.sigmas.size() > AQV_MSRCR_MAX_SCALES) bad("at most " + std::to_string(AQV_MSRCR_MAX_SCALES) + " sigmas are supported");
  for (float s : p.sigmas)
    if (!std::isfinite(s) || s <= 0.0f || s > 10000.0f) bad("sigma " + std::to_string(s) + " is outside (0, 10000]");
  if (!(p.low_clip_percent >= 0 && p.low_clip_percent < 100)) bad("low clip percent must be in [0, 100)");
  if (!(p.high_clip_percent >= 0 && p.high_clip_percent < 100)) bad("high clip percent must be in [0, 100)");
  if (!(p.low_clip_percent + p.high_clip_percent < 100)) bad("low + high clip percents must stay below 100");
  if (!(p.alpha >= 1.0f && p.alpha <= 1000.0f)) bad("alpha must be in [1, 1000]");
  if (!std::isfinite(p.gain) || !std::isfinite(p.offset)) bad("gain and offset must be finite");
  if (p.sigma_reference_width < 0) bad("sigma reference width must be >= 0");
  if (p.box_passes < 1 || p.box_passes > AQV_MSRCR_MAX_BOX_PASSES)
    bad("box passes must be in [1, " + std::to_string(AQV_MSRCR_MAX_BOX_PASSES) + "]");
}

}  // namespace aquavis
