// aquavis enhance INPUT -o OUTPUT: MSRCR on an image, a folder of images or a video.
#include <spdlog/spdlog.h>

#include "aquavis/enhancer.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"
#include "enhance_options.hpp"
#include "frame_loop.hpp"
#include "stop_signals.hpp"

namespace aquavis::cli {
namespace {

struct EnhanceCommand {
  std::string input, output;
  bool quiet = false;
  EnhanceOptions msrcr;
  DeviceOptions device;

  void run() const {
    const MsrcrParams params = msrcr.params();
    auto source = io::open_source(input);
    // The output and the device are opened at the first decodable frame: a bad input writes nothing.
    std::unique_ptr<io::FrameSink> sink;
    std::unique_ptr<Device> dev;
    std::unique_ptr<FrameEnhancer> enhancer;
    FrameHandlers handlers;
    handlers.on_frame = [&](const FrameSlot& slot) {
      if (!slot.frame) return;  // a corrupt file of a folder: no output file for it
      if (!sink) {
        sink = io::open_sink(output, source->kind(), source->fps());
        dev = device.open();
        enhancer = std::make_unique<FrameEnhancer>(*dev, params);
      }
      io::Frame enhanced{enhancer->enhance(slot.frame->image.view()), slot.frame->name, slot.frame->index};
      const HoldStopSignals whole_file;  // a second Ctrl-C lands once the image is renamed into place
      sink->write(enhanced);
    };
    handlers.close = [&] {
      if (sink) sink->close();
    };
    handlers.report = [&](const LoopResult& result) {
      const int written = sink ? sink->frames_written() : 0;
      const std::string corrupt = result.corrupt_note();
      if (result.end == LoopEnd::error || result.end == LoopEnd::input_lost) {
        if (written > 0)
          spdlog::error("wrote {} complete frame(s) to {} before {}; the rest is not written", written, output,
                        result.end == LoopEnd::error ? "the error below" : "the input was lost");
        return;
      }
      spdlog::info("enhanced {} frame(s) into {}{}{}", written, output, corrupt.empty() ? "" : ", " + corrupt,
                   result.end == LoopEnd::end_of_input ? "" : "; ended: " + result.reason());
    };
    run_frame_loop(*source, {input, 0, !quiet && source->frame_count().value_or(100) > 3}, handlers);
  }
};

}  // namespace

void add_enhance_command(CLI::App& app) {
  auto cmd_state = std::make_shared<EnhanceCommand>();
  auto* cmd = app.add_subcommand("enhance", "underwater enhancement (MSRCR) of an image, a folder of images or a video");
  cmd->add_option("INPUT", cmd_state->input, "image file, folder of images, or video")->required();
  cmd->add_option("-o,--output", cmd_state->output, "output of the same kind: image, folder (names kept) or video")->required();
  cmd->add_flag("-q,--quiet", cmd_state->quiet, "no progress line");
  cmd_state->msrcr.add_to(*cmd);
  cmd_state->device.add_to(*cmd);
  cmd->callback([cmd_state] { cmd_state->run(); });
}

}  // namespace aquavis::cli
