// render/viewer.hpp
// The live VTK scene: a surface (membrane or heart patch) whose points and colours are updated in
// place every frame (never rebuilt), coloured by displacement magnitude or von Mises stress with
// a scalar bar; tracked dots as small spheres (valid white, lost red); the stylus, its proxy and the force
// as an arrow scaled in N; a heads-up line (vision fps, FEM Hz, haptic Hz, force) and a warning
// when the force passes the safe limit. On screen with mouse/keyboard, or off screen for
// screenshots and PNG frame sequences (needs an X server: xvfb-run). VTK stays behind a pimpl.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "render/boundary_surface.hpp"
#include "render/interactive_stylus.hpp"

namespace beatsim::render {

enum class ColourBy { displacement, von_mises };

struct ViewerOptions {
  int width = 1024, height = 768;  // pixels
  bool offscreen = false;
  ColourBy colour_by = ColourBy::displacement;
  // Colour range [lo, hi] in mm or MPa. hi <= lo: automatic, grows to the largest value seen so
  // far (never shrinks, so a colour means the same thing all session).
  double scalar_lo = 0, scalar_hi = 0;
  double force_mm_per_N = 10;  // arrow length per newton
  double dot_radius_mm = 0.8;
  double safe_force_N = std::numeric_limits<double>::infinity();  // warning above this |F|
  std::string title = "beatsim";
};

struct ToolState {
  bool visible = false;
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();   // device tip (mm)
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();    // god-object / surface contact point (mm)
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // force on the user's hand (N)
  bool contact = false;
};

struct HudInfo {
  double vision_fps = std::numeric_limits<double>::quiet_NaN();  // NaN: shown as "-"
  double fem_hz = std::numeric_limits<double>::quiet_NaN();
  double haptic_hz = std::numeric_limits<double>::quiet_NaN();
  std::string status;  // free text appended to the line (mode, time, ...)
};

class Viewer {
 public:
  // surface: topology fixed for the viewer's life; its vertices are the rest positions.
  Viewer(const Surface& surface, const ViewerOptions& options);
  ~Viewer();
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  // In-place updates (no VTK object is created after construction, except when the number of
  // dots changes). positions: #V by 3 (mm); scalars: #V (mm or MPa). Throws std::invalid_argument
  // on a size mismatch; non-finite values are drawn as the range's low end, never passed on.
  void set_surface(const Eigen::MatrixX3d& positions, const Eigen::VectorXd& scalars);
  void set_dots(const Eigen::MatrixX3d& dots, const std::vector<std::uint8_t>& valid);
  void set_tool(const ToolState& tool);
  void set_hud(const HudInfo& hud);
  // A polyline (e.g. the whole recorded stylus path, #k by 3 mm); rebuilt, so call it rarely.
  void set_path(const Eigen::MatrixX3d& path);

  void render();  // returns when the GPU has finished the frame
  // The last rendered frame to PNG (renders first when nothing has been rendered).
  void screenshot(const std::filesystem::path& png);
  // Frame sequence for movies: <dir>/frame_000042.png; returns the file written.
  std::filesystem::path save_frame(const std::filesystem::path& dir, int index);
  bool force_warning() const;  // the last set_tool() force was above the safe limit

  // On-screen loop: keys and Ctrl+drag go to the stylus (may be null: camera only, q quits);
  // every key press reaches on_key with its VTK keysym and the stylus' SessionKey; tick() runs
  // every period_s and returns false to stop. Blocks until quit.
  using KeyHandler = std::function<void(const std::string& keysym, SessionKey key)>;
  void run(InteractiveStylus* stylus, const std::function<bool()>& tick, const KeyHandler& on_key,
           double period_s = 1.0 / 30);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Per-vertex displacement magnitude |positions - rest| (mm).
Eigen::VectorXd displacement_magnitude(const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& positions);

}  // namespace beatsim::render
