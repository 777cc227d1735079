// beatsim replay: play back a recorded training session in the viewer (play, pause, seek).
#ifdef BEATSIM_WITH_VTK
#include <memory>
#include <string>

#include "apps/command.hpp"
#include "apps/session/replay.hpp"

namespace beatsim::app {
namespace {

struct ReplayArgs {
  std::string session;
  session::ReplayOptions options;
};

void run(const ReplayArgs& a) {
  session::SessionReplay replay(a.session, a.options);
  if (a.options.offscreen)
    replay.run_offscreen();
  else
    replay.run_interactive();
}

const Command command(70, [](CLI::App& root) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = root.add_subcommand(
      "replay",
      "Replay a recorded training session in the viewer: the tissue surface over time (coloured by\n"
      "|u|, mm), tracked dots (red = lost), the stylus path, stylus, proxy and force arrow (N), with\n"
      "the safe-force warning.\n"
      "Keys: space play/pause, Left/Right seek 1 s, Home/End, +/- speed, q quit. Off screen (under\n"
      "xvfb-run): --screenshot at --time, or the whole session as PNG --frames for a movie.\n"
      "A session is a directory with session.csv, meta.txt and surface.pvd (see render/session.hpp);\n"
      "'beatsim view --record DIR' writes one.\n"
      "Example: xvfb-run -a beatsim replay sessions/trainee1 --offscreen --time 2 --screenshot t2.png");
  cmd->add_option("SESSION", args->session, "Session directory")->required();
  cmd->add_flag("--offscreen", args->options.offscreen, "Render without a window");
  cmd->add_option("--screenshot", args->options.screenshot, "PNG of the frame at --time (off screen)");
  cmd->add_option("--frames", args->options.frames, "Directory for frame_000000.png ... (off screen)");
  cmd->add_option("--time", args->options.time,
                  "Seek to this time from the session start, s (default: start; "
                  "--screenshot default: the end)");
  cmd->add_option("--fps", args->options.fps, "Frames per second of playback / of --frames")
      ->capture_default_str();
  cmd->add_option("--speed", args->options.speed, "Playback speed factor")->capture_default_str();
  cmd->add_option("--safe-limit", args->options.safe_limit,
                  "Safe force, N (default: the session's meta, else 1.5)");
  cmd->add_option("--width", args->options.width, "Window width, pixels")->capture_default_str();
  cmd->add_option("--height", args->options.height, "Window height, pixels")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
