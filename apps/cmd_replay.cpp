// beatsim replay: play back a recorded training session in the viewer (play, pause, seek).
#ifdef BEATSIM_WITH_VTK
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "apps/command.hpp"
#include "render/session.hpp"
#include "render/viewer.hpp"
#include "render/vtk_io.hpp"

namespace beatsim::app {
namespace {
namespace fs = std::filesystem;

struct ReplayArgs {
  std::string session;
  bool offscreen = false;
  std::string screenshot, frames;
  double time = -1;
  double fps = 30;
  double speed = 1;
  double safe_limit = 0;  // 0: from meta.txt, else 1.5 N
  int width = 1024, height = 768;
};

double safe_limit_of(const render::SessionLog& log, double given) {
  if (given > 0) return given;
  if (given < 0) throw std::invalid_argument("--safe-limit must be > 0 N");
  const auto it = log.meta.find("safe_force_N");
  if (it == log.meta.end()) return 1.5;
  try {
    const double v = std::stod(it->second);
    if (v > 0 && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument((log.dir / "meta.txt").string() + ": safe_force_N '" + it->second +
                              "' is not a positive number");
}

// The session's surface frames: times, files and the topology with rest positions.
struct SurfaceTrack {
  std::vector<double> times;
  std::vector<fs::path> files;
  render::Surface rest;
  int loaded = -1;
  render::PolyFrame frame;
};

SurfaceTrack load_track(const fs::path& dir) {
  SurfaceTrack tr;
  const fs::path pvd = dir / "surface.pvd";
  if (!fs::exists(pvd)) throw std::invalid_argument(pvd.string() + ": the session has no surface series");
  for (const auto& [t, f] : render::read_pvd(pvd)) {
    tr.times.push_back(t);
    tr.files.push_back(f);
  }
  if (tr.files.empty()) throw std::invalid_argument(pvd.string() + ": the surface series is empty");
  const render::PolyFrame first = render::read_vtp(tr.files[0], "displacement");
  if (first.values.cols() != 3)
    throw std::invalid_argument(tr.files[0].string() + ": 'displacement' must have 3 components");
  tr.rest.vertices = first.points - first.values;
  tr.rest.triangles = first.triangles;
  return tr;
}

void run(const ReplayArgs& a) {
  const render::SessionLog log = render::read_session_log(a.session);
  const double limit = safe_limit_of(log, a.safe_limit);
  if (!(a.fps > 0 && a.fps <= 1000)) throw std::invalid_argument("--fps must lie in (0, 1000]");
  if (!(a.speed > 0 && a.speed <= 100)) throw std::invalid_argument("--speed must lie in (0, 100]");
  if (!a.offscreen && (!a.screenshot.empty() || !a.frames.empty()))
    throw std::invalid_argument("--screenshot and --frames need --offscreen");
  SurfaceTrack track = load_track(a.session);
  std::vector<double> sample_times;
  for (const auto& s : log.samples) sample_times.push_back(s.t);
  const double t0 = log.samples.front().t, t1 = log.samples.back().t;

  render::ViewerOptions opt;
  opt.offscreen = a.offscreen;
  opt.width = a.width;
  opt.height = a.height;
  opt.safe_force_N = limit;
  opt.title = "beatsim replay: " + a.session;
  render::Viewer viewer(track.rest, opt);
  const size_t step = std::max<size_t>(1, log.samples.size() / 5000);
  Eigen::MatrixX3d path((log.samples.size() + step - 1) / step, 3);
  for (size_t i = 0, r = 0; i < log.samples.size(); i += step, ++r)
    path.row(static_cast<Eigen::Index>(r)) = log.samples[i].stylus.transpose();
  viewer.set_path(path);

  // Tracked points, when the session has them.
  std::vector<double> dot_times;
  std::vector<fs::path> dot_files;
  if (fs::exists(fs::path(a.session) / "dots.pvd"))
    for (const auto& [t, f] : render::read_pvd(fs::path(a.session) / "dots.pvd")) {
      dot_times.push_back(t);
      dot_files.push_back(f);
    }
  int dots_loaded = -1;
  std::vector<std::uint8_t> valid;

  bool playing = true;
  double speed = a.speed;
  auto show = [&](double t) {
    const int f = static_cast<int>(render::frame_at(track.times, t));
    if (f != track.loaded) {
      track.frame = render::read_vtp(track.files[static_cast<size_t>(f)], "displacement");
      if (track.frame.points.rows() != track.rest.vertices.rows() || track.frame.values.cols() != 3)
        throw std::invalid_argument(track.files[static_cast<size_t>(f)].string() +
                                    ": the surface changed its vertex count or lost 'displacement'");
      track.loaded = f;
      viewer.set_surface(track.frame.points, track.frame.values.rowwise().norm());
    }
    if (!dot_files.empty()) {
      const int df = static_cast<int>(render::frame_at(dot_times, t));
      if (df != dots_loaded) {
        const render::PolyFrame d = render::read_vtp(dot_files[static_cast<size_t>(df)], "valid");
        valid.resize(static_cast<size_t>(d.points.rows()));
        for (Eigen::Index i = 0; i < d.points.rows(); ++i)
          valid[static_cast<size_t>(i)] = d.values(i, 0) != 0;
        viewer.set_dots(d.points, valid);
        dots_loaded = df;
      }
    }
    const render::SessionSample& s = log.samples[render::frame_at(sample_times, t)];
    viewer.set_tool({true, s.stylus, s.proxy, s.force, s.contact});
    char status[160];
    std::snprintf(status, sizeof status, "replay %.2f / %.2f s | x%.2g | %s", t - t0, t1 - t0, speed,
                  playing ? "playing" : "paused");
    viewer.set_hud({std::nan(""), std::nan(""), std::nan(""), status});
  };

  if (a.offscreen) {
    bool warned = false;
    auto report_warning = [&](double t) {
      if (viewer.force_warning() && !warned)
        std::cerr << "replay: WARNING t = " << t << " s: force above " << limit << " N\n";
      warned = viewer.force_warning();
    };
    if (!a.frames.empty()) {
      const int n = static_cast<int>(std::floor((t1 - t0) * a.fps / speed)) + 1;
      for (int i = 0; i < n; ++i) {
        const double t = t0 + i * speed / a.fps;
        show(t);
        viewer.render();
        viewer.save_frame(a.frames, i);
        report_warning(t);
        if (i % 30 == 0) std::cerr << "replay: frame " << i << "/" << n << "\r" << std::flush;
      }
      std::cerr << "\n";
      std::cout << "frames " << a.frames << "/frame_*.png (" << n << ")\n";
    }
    if (!a.screenshot.empty()) {
      const double t = a.time >= 0 ? t0 + a.time : t1;
      show(std::min(t, t1));
      viewer.render();
      viewer.screenshot(a.screenshot);
      report_warning(t);
      std::cout << "screenshot " << a.screenshot << "\n";
    }
    return;
  }

  double t = a.time >= 0 ? std::min(t0 + a.time, t1) : t0;
  auto last = std::chrono::steady_clock::now();
  auto tick = [&]() {
    const auto now = std::chrono::steady_clock::now();
    if (playing) t = std::min(t1, t + speed * std::chrono::duration<double>(now - last).count());
    last = now;
    if (t >= t1) playing = false;
    show(t);
    return true;
  };
  auto key = [&](const std::string& k, render::SessionKey) {
    if (k == "space") playing = !playing;
    if (k == "Left") t = std::max(t0, t - 1);
    if (k == "Right") t = std::min(t1, t + 1);
    if (k == "Home") t = t0;
    if (k == "End") t = t1;
    if (k == "plus" || k == "equal" || k == "KP_Add") speed = std::min(100.0, speed * 2);
    if (k == "minus" || k == "KP_Subtract") speed = std::max(1.0 / 16, speed / 2);
  };
  std::cerr << "replay: space play/pause | Left/Right seek 1 s | Home/End | +/- speed | q quit\n";
  viewer.run(nullptr, tick, key, 1.0 / a.fps);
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
  cmd->add_flag("--offscreen", args->offscreen, "Render without a window");
  cmd->add_option("--screenshot", args->screenshot, "PNG of the frame at --time (off screen)");
  cmd->add_option("--frames", args->frames, "Directory for frame_000000.png ... (off screen)");
  cmd->add_option("--time", args->time,
                  "Seek to this time from the session start, s (default: start; "
                  "--screenshot default: the end)");
  cmd->add_option("--fps", args->fps, "Frames per second of playback / of --frames")->capture_default_str();
  cmd->add_option("--speed", args->speed, "Playback speed factor")->capture_default_str();
  cmd->add_option("--safe-limit", args->safe_limit, "Safe force, N (default: the session's meta, else 1.5)");
  cmd->add_option("--width", args->width, "Window width, pixels")->capture_default_str();
  cmd->add_option("--height", args->height, "Window height, pixels")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace beatsim::app
#endif  // BEATSIM_WITH_VTK
