// The annotated frame of `aquavis run --video`: what the pipeline saw, drawn on the input frame.
#pragma once
#include "aquavis/pipeline.hpp"

namespace aquavis::cli {

// B,G,R copy of `frame` (grey frames are made colour) with the detected regions (thin yellow), the track
// box coloured by its state (green tracking, orange predicted, red lost), the image centre, and two text
// lines: frame number, time and mode; the guidance command, offset and size ratio.
HostImage annotate(const HostImage& frame, const PipelineFrame& r, int frame_number);

}  // namespace aquavis::cli
