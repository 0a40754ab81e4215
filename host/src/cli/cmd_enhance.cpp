// aquavis enhance INPUT -o OUTPUT: MSRCR on an image, a folder of images or a video.
#include <spdlog/spdlog.h>

#include "aquavis/enhancer.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "cli_common.hpp"
#include "enhance_options.hpp"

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
    auto first = source->next();  // read before anything is created: a bad input writes nothing
    if (!first) throw Error(ErrorKind::io, input + ": no frames");
    auto sink = io::open_sink(output, source->kind(), source->fps());
    auto dev = device.open();
    FrameEnhancer enhancer(*dev, params);
    Progress progress(source->frame_count(), !quiet && source->frame_count().value_or(100) > 3);
    try {
      for (std::optional<io::Frame> frame = std::move(first); frame; frame = source->next()) {
        io::Frame out{enhancer.enhance(frame->image.view()), frame->name, frame->index};
        sink->write(out);
        progress.tick();
      }
      sink->close();
    } catch (const Error&) {
      progress.done();
      sink->close();
      if (sink->frames_written() > 0)
        spdlog::error("wrote {} complete frame(s) to {} before the error below; the rest is not written",
                      sink->frames_written(), output);
      throw;
    }
    progress.done();
    spdlog::info("enhanced {} frame(s) into {}", sink->frames_written(), output);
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
