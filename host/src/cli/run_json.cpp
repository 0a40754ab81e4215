#include "run_json.hpp"

#include <string>

namespace aquavis::cli {

nlohmann::json frame_json(int frame_number, double t, const PipelineFrame& r) {
  nlohmann::json line{{"frame", frame_number}, {"t", t}, {"mode", std::string(to_string(r.mode))},
                      {"regions", nlohmann::json::array()}, {"track", nullptr}, {"guidance", nullptr},
                      {"ms", {{"enhance", r.enhance_ms}, {"detect", r.detect_ms}, {"track", r.track_ms}, {"total", r.total_ms}}}};
  for (const auto& reg : r.regions) line["regions"].push_back({{"box", {reg.box.x, reg.box.y, reg.box.w, reg.box.h}}, {"area", reg.area}});
  if (r.track)
    line["track"] = {{"box", {r.track->box.x, r.track->box.y, r.track->box.w, r.track->box.h}},
                     {"state", std::string(to_string(r.track->state))}, {"score", r.track->score},
                     {"tracker", r.tracker}};
  if (r.guidance)
    line["guidance"] = {{"offset", {r.guidance->offset_x, r.guidance->offset_y}}, {"size_ratio", r.guidance->size_ratio},
                        {"command", std::string(to_string(r.guidance->command))}};
  return line;
}

}  // namespace aquavis::cli
