// Small shared helpers of the plain types: descriptions, view checks, parameter validation, errors.
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/image.hpp"
#include "aquavis/background_params.hpp"
#include "aquavis/msrcr_params.hpp"
#include "aquavis/fct_params.hpp"
#include "aquavis/region_params.hpp"
#include "background_constants.h"
#include "msrcr_constants.h"
#include "region_constants.h"
#include "fct_constants.h"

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

void check_desc(const ImageDesc& desc, const char* what) {
  if (desc.width < 1 || desc.height < 1)
    throw Error(ErrorKind::invalid_argument, std::string(what) + ": zero-sized image (" + to_string(desc) + ")");
  if (desc.channels < 1 || desc.channels > 4)
    throw Error(ErrorKind::invalid_argument, std::string(what) + ": unsupported channel count " + std::to_string(desc.channels));
}

void check_view(const ConstImageView& v, const char* what) {
  check_desc(v.desc, what);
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

void validate(const BackgroundParams& p) {
  auto bad = [](const std::string& m) { throw Error(ErrorKind::invalid_argument, "background model: " + m); };
  if (p.components < 3 || p.components > AQV_GMM_MAX_COMPONENTS) bad("components must be in [3, 5]");
  if (!(p.match_sigmas > 0.0f && p.match_sigmas <= 10.0f)) bad("match sigmas must be in (0, 10]");
  if (!(p.background_ratio > 0.0f && p.background_ratio < 1.0f)) bad("background ratio must be in (0, 1)");
  if (p.history < 1) bad("history must be >= 1");
  if (!(p.learning_rate <= 1.0f) || std::isnan(p.learning_rate)) bad("learning rate must be <= 1 (< 0: automatic, 0: frozen)");
  if (!(p.initial_sigma > 0.0f && p.initial_sigma <= 255.0f)) bad("initial sigma must be in (0, 255]");
  if (!(p.min_sigma > 0.0f && p.min_sigma <= p.initial_sigma)) bad("min sigma must be in (0, initial sigma]");
  if (!(p.initial_weight > AQV_GMM_MIN_WEIGHT && p.initial_weight < 1.0f)) bad("initial weight must be in (1e-6, 1)");
  if (!(p.foreground_rate_factor >= 0.0f && p.foreground_rate_factor <= 1.0f)) bad("foreground rate factor must be in [0, 1]");
}

void check_morphology(std::string_view passes) {
  if (passes.size() > AQV_MORPH_MAX_PASSES)
    throw Error(ErrorKind::invalid_argument, "morphology: at most " + std::to_string(AQV_MORPH_MAX_PASSES) + " passes, got " +
                                                 std::to_string(passes.size()) + " ('" + std::string(passes) + "')");
  for (char c : passes)
    if (c != 'e' && c != 'd')
      throw Error(ErrorKind::invalid_argument, "morphology: '" + std::string(passes) +
                                                   "' has a pass that is neither 'e' (erode) nor 'd' (dilate)");
}

void validate(const RegionParams& p) {
  check_morphology(p.morphology);
  if (p.min_area < 1) throw Error(ErrorKind::invalid_argument, "regions: min area must be >= 1, got " + std::to_string(p.min_area));
}

void validate(const FctParams& p) {
  auto bad = [](const std::string& m) { throw Error(ErrorKind::invalid_argument, "FCT: " + m); };
  if (p.features < 1 || p.features > AQV_FCT_MAX_FEATURES) bad("features must be in [1, " + std::to_string(AQV_FCT_MAX_FEATURES) + "]");
  if (p.min_rects < 1 || p.max_rects > AQV_FCT_MAX_RECTS || p.min_rects > p.max_rects)
    bad("rectangles per feature must satisfy 1 <= min <= max <= " + std::to_string(AQV_FCT_MAX_RECTS));
  if (p.positive_radius < 1) bad("positive radius must be >= 1");
  if (p.negative_inner < 0 || p.negative_outer <= p.negative_inner) bad("negative radii must satisfy 0 <= inner < outer");
  if (p.max_negatives < 1) bad("max negatives must be >= 1");
  if (!(p.learning_rate >= 0 && p.learning_rate < 1)) bad("learning rate must be in [0, 1)");
  if (p.coarse_radius < 1 || p.coarse_step < 1 || p.fine_radius < 1 || p.fine_step < 1) bad("search radii and steps must be >= 1");
  if (p.coarse_radius > 200 || p.fine_radius > 200 || p.negative_outer > 200) bad("radii above 200 px are not supported");
  if (!(p.min_sigma > 0) || !std::isfinite(p.min_sigma)) bad("min sigma must be > 0");
  if (!(p.process_noise > 0) || !(p.measurement_noise > 0)) bad("Kalman noise levels must be > 0");
  if (!(p.still_step_rate >= 0 && p.still_step_rate <= 1)) bad("still step rate must be in [0, 1]");
  if (!(p.min_confidence >= 0 && p.min_confidence < 10)) bad("min confidence must be in [0, 10)");
  if (!(p.confidence_memory > 0 && p.confidence_memory <= 1)) bad("confidence memory must be in (0, 1]");
  if (p.max_predicted < 0) bad("max predicted frames must be >= 0");
}

}  // namespace aquavis
