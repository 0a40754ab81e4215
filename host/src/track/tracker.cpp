// The host-frame entry points every tracker shares: upload into the tracker's own device image (in the
// submission of the frame's work), then the device-frame entry point.
#include "aquavis/error.hpp"
#include "aquavis/tracker.hpp"

namespace aquavis {

TrackResult Tracker::init(ConstImageView frame, const Box& box) {
  check_view(frame, "tracker frame");
  return init(TrackerFrame(upload_host_frame(frame, true), frame), box);
}

TrackResult Tracker::update(ConstImageView frame) {
  check_view(frame, "tracker frame");
  return update(TrackerFrame(upload_host_frame(frame, false), frame));
}

void Tracker::check_frame(const TrackerFrame& frame) {
  if (frame.host.data != nullptr && !(frame.host.desc == frame.image.desc()))
    throw Error(ErrorKind::invalid_argument, "the tracker frame's host pixels are " + to_string(frame.host.desc) +
                                                 " but its device image is " + to_string(frame.image.desc()));
}

}  // namespace aquavis
