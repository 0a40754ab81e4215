// Small shared helpers of the plain types: descriptions, view checks, parameter validation (against the
// ranges of param_ranges.cpp), errors.
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/image.hpp"
#include "aquavis/background_params.hpp"
#include "aquavis/msrcr_params.hpp"
#include "aquavis/fct_params.hpp"
#include "aquavis/param_ranges.hpp"
#include "aquavis/region_params.hpp"
#include "region_constants.h"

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
         (d.format == PixelFormat::u8 ? " u8" : d.format == PixelFormat::f32 ? " f32" : " s16");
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

namespace {

// The checks of one stage's parameters: a single field against its key's range (param_ranges.cpp, the
// range the dump shows), or anything else by hand; errors read "STAGE: NAME must be RANGE".
class Checks {
 public:
  explicit Checks(std::string stage) : stage_(std::move(stage)) {}
  [[noreturn]] void fail(const std::string& what) const { throw Error(ErrorKind::invalid_argument, stage_ + ": " + what); }
  void range(double value, std::string_view key, const std::string& name, const std::string& note = "") const {
    check_param_range(stage_, value, key, name, note);
  }

 private:
  std::string stage_;
};

}  // namespace

void validate(const MsrcrParams& p) {
  const Checks check("MSRCR");
  const ParamSpec& sigmas = param_spec("enhance.msrcr.sigmas");
  if (p.sigmas.empty()) check.fail("at least one sigma is needed");
  if (p.sigmas.size() > sigmas.max_items) check.fail("at most " + std::to_string(sigmas.max_items) + " sigmas are supported");
  for (float s : p.sigmas)
    if (!sigmas.range->contains(s)) check.fail("sigma " + std::to_string(s) + " is outside " + sigmas.range->text());
  check.range(p.low_clip_percent, "enhance.msrcr.low_clip_percent", "low clip percent");
  check.range(p.high_clip_percent, "enhance.msrcr.high_clip_percent", "high clip percent");
  if (!(p.low_clip_percent + p.high_clip_percent < 100)) check.fail("low + high clip percents must stay below 100");
  check.range(p.alpha, "enhance.msrcr.alpha", "alpha");
  if (!std::isfinite(p.gain) || !std::isfinite(p.offset)) check.fail("gain and offset must be finite");
  check.range(p.sigma_reference_width, "enhance.msrcr.sigma_reference_width", "sigma reference width");
  check.range(p.box_passes, "enhance.msrcr.box_passes", "box passes");
}

void validate(const BackgroundParams& p) {
  const Checks check("background model");
  check.range(p.components, "detect.background.components", "components");
  check.range(p.match_sigmas, "detect.background.match_sigmas", "match sigmas");
  check.range(p.background_ratio, "detect.background.background_ratio", "background ratio");
  check.range(p.history, "detect.background.history", "history");
  check.range(p.learning_rate, "detect.background.learning_rate", "learning rate", " (< 0: automatic, 0: frozen)");
  check.range(p.initial_sigma, "detect.background.initial_sigma", "initial sigma");
  check.range(p.min_sigma, "detect.background.min_sigma", "min sigma");
  if (p.min_sigma > p.initial_sigma) check.fail("min sigma must be <= initial sigma");
  check.range(p.initial_weight, "detect.background.initial_weight", "initial weight");
  check.range(p.foreground_rate_factor, "detect.background.foreground_rate_factor", "foreground rate factor");
  check.range(p.shadow_tau, "detect.background.shadow_tau", "shadow tau");
  if (p.shadow_label != 0 && p.shadow_label != 127)
    check.fail("shadow label must be 0 or 127, got " + std::to_string(p.shadow_label));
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
  Checks("regions").range(static_cast<double>(p.min_area), "detect.regions.min_area", "min area", ", got " + std::to_string(p.min_area));
}

void validate(const FctParams& p) {
  const Checks check("FCT");
  check.range(p.features, "track.fct.features", "features");
  check.range(p.min_rects, "track.fct.min_rects", "min rects");
  check.range(p.max_rects, "track.fct.max_rects", "max rects");
  if (p.min_rects > p.max_rects) check.fail("rectangles per feature must satisfy min rects <= max rects");
  check.range(p.positive_radius, "track.fct.positive_radius", "positive radius");
  check.range(p.negative_inner, "track.fct.negative_inner", "negative inner radius");
  check.range(p.negative_outer, "track.fct.negative_outer", "negative outer radius");
  if (p.negative_outer <= p.negative_inner) check.fail("negative radii must satisfy inner < outer");
  check.range(p.max_negatives, "track.fct.max_negatives", "max negatives");
  check.range(p.learning_rate, "track.fct.learning_rate", "learning rate");
  check.range(p.coarse_radius, "track.fct.coarse_radius", "coarse radius");
  check.range(p.coarse_step, "track.fct.coarse_step", "coarse step");
  check.range(p.fine_radius, "track.fct.fine_radius", "fine radius");
  check.range(p.fine_step, "track.fct.fine_step", "fine step");
  check.range(p.min_sigma, "track.fct.min_sigma", "min sigma");
  if (!std::isfinite(p.min_sigma)) check.fail("min sigma must be finite");
  check.range(p.process_noise, "track.kalman.process_noise", "Kalman process noise");
  check.range(p.measurement_noise, "track.kalman.measurement_noise", "Kalman measurement noise");
  check.range(p.still_step_rate, "track.kalman.still_step_rate", "still step rate");
  check.range(p.innovation_gate, "track.kalman.gate", "innovation gate");
  check.range(p.min_confidence, "track.state.min_confidence", "min confidence");
  check.range(p.confidence_memory, "track.state.confidence_memory", "confidence memory");
  check.range(p.max_predicted, "track.state.max_predicted", "max predicted frames");
}

}  // namespace aquavis
