#include "run_summary.hpp"

namespace aquavis::cli {

void RunStats::add(const PipelineFrame& r, PipelineMode mode_after, bool enhanced) {
  if (enhanced) enhance_ms_.add(r.enhance_ms);
  if (r.detected) detect_ms_.add(r.detect_ms);
  if (r.track) track_ms_.add(r.track_ms);
  if (r.stereo) {
    stereo_ms_.add(r.stereo_ms);
    altitude_frames_ += r.altitude.has_value();
    ranged_tracks_ += r.track_range.has_value();
  }
  total_ms_.add(r.total_ms);
  track_frames_ += r.mode == PipelineMode::track;
  mode_changes_ += mode_after != last_mode_;
  last_mode_ = mode_after;
}

void RunStats::print(std::ostream& out, const RunEnd& end) const {
  const double fps = end.seconds > 0 ? double(frames()) / end.seconds : 0.0;
  out << "run: " << frames() << " frames on " << end.device << ", " << fps << " fps end to end, " << mode_changes_ << " mode changes ("
      << frames() - track_frames_ << " frames in detect mode, " << track_frames_ << " in track mode)\n";
  for (const auto& [name, v] : {std::pair{"enhance", &enhance_ms_}, std::pair{"detect", &detect_ms_}, std::pair{"track", &track_ms_},
                                std::pair{"total", &total_ms_}})
    out << "run: " << name << " ms p50 " << v->quantile(0.5) << " p95 " << v->quantile(0.95) << " p99 " << v->quantile(0.99) << " ("
        << v->count() << " frames)\n";
  if (!end.stereo.empty()) {
    out << "run: stereo source: " << end.stereo << "; matched " << stereo_ms_.count() << " pairs, mean stereo " << stereo_ms_.mean()
        << " ms (p95 " << stereo_ms_.quantile(0.95) << "); the altitude on " << altitude_frames_ << " of them, the track's range on " << ranged_tracks_ << "\n";
  }
  out << "run: input " << end.input << "; ended: " << end.reason << "\n";
  if (!corrupt.empty()) out << "run: " << corrupt << "\n";
  if (size_changes > 0) out << "run: " << size_changes << " frame size change(s): the pipeline restarted in detect mode\n";
  out << std::flush;
}

}  // namespace aquavis::cli
