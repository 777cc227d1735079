// apps/session/replay.hpp
// Plays a recorded session directory (render/session.hpp: session.csv, surface.pvd, dots.pvd) back
// in the viewer: the surface frame, the tracked dots and the tool at a session time; off screen as
// a PNG sequence or one screenshot, on screen with play/pause/seek/speed keys. Only with VTK
// (beatsim::session_view).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "render/session.hpp"
#include "render/viewer.hpp"
#include "render/vtk_io.hpp"

namespace beatsim::session {

struct ReplayOptions {
  bool offscreen = false;
  std::string screenshot, frames;  // off screen
  double time = -1;                // s from the start; < 0: the start (screenshot: the end)
  double fps = 30, speed = 1;
  double safe_limit = 0;  // N; 0: the session's meta.txt, else 1.5
  int width = 1024, height = 768;
};

// The safe force of a session: given (> 0), else its meta.txt's safe_force_N, else 1.5 N. Throws
// std::invalid_argument for a negative limit or a meta value that is no positive number.
double safe_limit_of(const render::SessionLog& log, double given);

class SessionReplay {
 public:
  // Reads the log and the surface series; throws std::invalid_argument naming the file.
  SessionReplay(const std::filesystem::path& dir, const ReplayOptions& options);
  ~SessionReplay();
  SessionReplay(const SessionReplay&) = delete;
  SessionReplay& operator=(const SessionReplay&) = delete;
  void run_offscreen();  // --frames and/or --screenshot, to stdout what it wrote
  void run_interactive();

 private:
  void show(double t);
  void warn_once(double t);
  struct Track {
    std::vector<double> times;
    std::vector<std::filesystem::path> files;
    int loaded = -1;
  };
  ReplayOptions options_;
  render::SessionLog log_;
  double limit_, t0_, t1_;
  Track surface_, dots_;
  render::Surface rest_;
  std::vector<double> sample_times_;
  std::vector<std::uint8_t> valid_;
  std::unique_ptr<render::Viewer> viewer_;
  bool playing_ = true, warned_ = false;
  double speed_;
};

}  // namespace beatsim::session
