#include "run_json.hpp"

#include <string>

namespace aquavis::cli {
namespace {

// A box's depth statistics; null when it holds no valid disparity.
nlohmann::json depth_json(const std::optional<DepthStats>& d) {
  if (!d) return nullptr;
  return {{"median", d->median}, {"iqr", d->iqr}, {"mad", d->mad}, {"samples", d->samples}};
}

}  // namespace

nlohmann::json frame_json(int frame_number, double t, const PipelineFrame& r) {
  nlohmann::json line{{"frame", frame_number}, {"t", t}, {"mode", std::string(to_string(r.mode))},
                      {"regions", nlohmann::json::array()}, {"track", nullptr}, {"guidance", nullptr},
                      {"ms", {{"enhance", r.enhance_ms}, {"detect", r.detect_ms}, {"track", r.track_ms}, {"total", r.total_ms}}}};
  for (std::size_t i = 0; i < r.regions.size(); ++i) {
    const auto& reg = r.regions[i];
    nlohmann::json region{{"box", {reg.box.x, reg.box.y, reg.box.w, reg.box.h}}, {"area", reg.area}};
    if (r.stereo) region["range"] = depth_json(r.region_ranges[i]);
    line["regions"].push_back(std::move(region));
  }
  if (r.track) {
    line["track"] = {{"box", {r.track->box.x, r.track->box.y, r.track->box.w, r.track->box.h}},
                     {"state", std::string(to_string(r.track->state))}, {"score", r.track->score},
                     {"tracker", r.tracker}};
    if (r.stereo) line["track"]["range"] = depth_json(r.track_range);
  }
  if (r.guidance) {
    line["guidance"] = {{"offset", {r.guidance->offset_x, r.guidance->offset_y}}, {"size_ratio", r.guidance->size_ratio},
                        {"command", std::string(to_string(r.guidance->command))}, {"by", std::string(to_string(r.guidance->by))}};
    if (r.guidance->range_ratio) line["guidance"]["range_ratio"] = *r.guidance->range_ratio;
  }
  if (r.stereo) {
    line["altitude"] = depth_json(r.altitude);
    line["ms"]["stereo"] = r.stereo_ms;
  }
  return line;
}

}  // namespace aquavis::cli
