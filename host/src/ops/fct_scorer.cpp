// The FCT family's checks, for every backend: what reference::fct::run_frame needs, and what the kernels
// rely on (they read the integral image without bounds checks, so every rectangle lies inside the box).
#include "aquavis/ops/fct_scorer.hpp"

#include "fct_constants.h"

namespace aquavis {

void FctScorer::check(const Spec& spec) {
  if (spec.channels != 1 && spec.channels != 3)
    throw Error(ErrorKind::invalid_argument, "FCT frames have 1 or 3 channels, got " + std::to_string(spec.channels));
  const reference::fct::FrameSetup& setup = spec.setup;
  const reference::fct::FeatureBank& bank = setup.bank;
  if (setup.frame_width < 1 || setup.frame_height < 1 || bank.box_w < 1 || bank.box_h < 1 || bank.box_w > setup.frame_width ||
      bank.box_h > setup.frame_height)
    throw Error(ErrorKind::invalid_argument, "FCT: a " + std::to_string(bank.box_w) + "x" + std::to_string(bank.box_h) +
                                                 " box does not fit a " + std::to_string(setup.frame_width) + "x" +
                                                 std::to_string(setup.frame_height) + " frame");
  if (bank.count < 1 || bank.count > AQV_FCT_MAX_FEATURES || bank.words.size() != std::size_t(bank.count) * AQV_FCT_FEATURE_WORDS)
    throw Error(ErrorKind::invalid_argument, "FCT: the feature bank must hold 1 to " + std::to_string(AQV_FCT_MAX_FEATURES) +
                                                 " features of " + std::to_string(AQV_FCT_FEATURE_WORDS) + " words each");
  for (int i = 0; i < bank.count; ++i) {
    const std::int32_t* f = bank.feature(i);
    bool ok = f[0] >= 1 && f[0] <= AQV_FCT_MAX_RECTS;
    for (int r = 0; ok && r < f[0]; ++r) {
      const std::int32_t* rect = f + 1 + 5 * r;  // x, y, w, h, sign
      ok = rect[0] >= 0 && rect[1] >= 0 && rect[2] >= 1 && rect[3] >= 1 && rect[2] <= bank.box_w - rect[0] &&
           rect[3] <= bank.box_h - rect[1] && (rect[4] == 1 || rect[4] == -1);
    }
    if (!ok) throw Error(ErrorKind::invalid_argument, "FCT: feature " + std::to_string(i) + " of the bank is malformed");
  }
  if (setup.coarse.empty() || setup.fine.empty() || setup.positives.empty())
    throw Error(ErrorKind::invalid_argument, "FCT: the coarse, fine and positive offset lists must not be empty");
}

FctScorer::FctScorer(const Spec& spec)
    : setup_(spec.setup), frame_{spec.setup.frame_width, spec.setup.frame_height, spec.channels, PixelFormat::u8} {}

void FctScorer::enqueue(Stream& stream, const DeviceImage& frame, const reference::fct::ScoreTerms& terms,
                        const reference::fct::FrameInput& input) {
  if (!(frame.desc() == frame_))
    throw Error(ErrorKind::invalid_argument, "FCT planned for " + to_string(frame_) + " frames got " + to_string(frame.desc()));
  const reference::fct::FeatureBank& bank = setup_.bank;
  if (!reference::fct::fits(input.start, bank.box_w, bank.box_h, setup_.frame_width, setup_.frame_height))
    throw Error(ErrorKind::invalid_argument, "FCT: the start position must keep the box inside the frame");
  if (input.search && terms.words.size() != std::size_t(bank.count) * AQV_FCT_TERM_WORDS)
    throw Error(ErrorKind::invalid_argument, "FCT: a search needs the classifier terms of all " + std::to_string(bank.count) +
                                                 " features");
  record(stream, frame, terms, input);
}

}  // namespace aquavis
