// One JSON line of `aquavis run` per frame (the schema of issue 6, documented in docs/pipeline.md).
#pragma once
#include <nlohmann/json.hpp>

#include "aquavis/pipeline.hpp"

namespace aquavis::cli {

// {"frame" (1-based), "t" (s), "mode", "regions": [{"box": [x,y,w,h], "area"}], "track": {"box", "state",
//  "score", "tracker" (Tracker::describe: "nano (OpenCV DNN on the CPU)", "fct", ...)} or null,
//  "guidance": {"offset": [x,y], "size_ratio", "command", "by": "size" | "range", "range_ratio" (by range)} or null,
//  "ms": {"enhance", "detect", "track", "total"}}
// On the frames a stereo source was matched on, every region and the track also hold "range" and the
// line "altitude": {"median", "iqr", "mad", "samples"} (the rig's units) or null, and "ms" "stereo".
nlohmann::json frame_json(int frame_number, double t, const PipelineFrame& r);

}  // namespace aquavis::cli
