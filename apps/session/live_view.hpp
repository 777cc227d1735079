// apps/session/live_view.hpp
// The viewer side of `beatsim view`: a SessionRunner in the background, the VTK viewer polling its
// snapshot at <= fps. Off screen a device drives the session for its duration (screenshot, PNG
// frames, a recorded session directory whose samples are the loop's 1 kHz per-tick log); on screen
// the stylus is the user's, the c and f keys switch the loop's modes and v records at the frame
// rate. Only with VTK (beatsim::session_view).
#pragma once

#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/session/runner.hpp"
#include "apps/session/view_frame.hpp"
#include "haptic/input_device.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"
#include "render/viewer.hpp"

namespace beatsim::session {

struct LiveViewOptions {
  bool offscreen = false;
  std::string screenshot, frames, record;  // off screen (record: also on screen, the v key's directory)
  double fps = 30;                         // viewer frames per second, <= 30
  double duration = 4;                     // s, off screen
  double time = -1;                        // s of the screenshot; < 0: mid session
  double safe_limit = 1.5;                 // N
  int width = 1024, height = 768;
};

// The viewer thread's frame times: update + render + glFinish (wall) and its CPU time (the GL
// driver's own threads, llvmpipe under Xvfb, are not in it). The first frame compiles the shaders
// and is reported apart.
struct FrameTimes {
  std::vector<double> wall_ms, cpu_ms;
  double first_ms = -1;  // < 0: no frame
  void add(double wall_s, double cpu_s);
};

class LiveView {
 public:
  // runner: started; its first snapshot sizes the frame. input: the interactive device or null.
  // top_z: the surface height under the centre; beat_radius (mm): the stylus's workspace.
  LiveView(SessionRunner& runner, const mesh::TetMesh& mesh, const mesh::Scene& scene,
           const LiveViewOptions& options, haptic::InputDevice* input, double top_z, double beat_radius);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;
  const ViewFrame& frame() const { return frame_; }

  // Off screen until the session ends; prints what it wrote to stdout.
  void run_offscreen(const std::map<std::string, std::string>& meta, const std::string& device_name);
  // On screen until q; then stops the session.
  void run_interactive(const std::map<std::string, std::string>& meta);
  const FrameTimes& times() const { return times_; }

 private:
  render::ToolState draw(const std::string& extra);
  void apply_toggles();
  void record_toggle(const std::map<std::string, std::string>& meta);
  bool tick(const std::map<std::string, std::string>& meta);

  SessionRunner& runner_;
  const mesh::Scene& scene_;
  LiveViewOptions options_;
  haptic::InputDevice* input_;
  double top_z_, beat_radius_;
  SessionSnapshot snap_;
  ViewFrame frame_;
  std::unique_ptr<render::Viewer> viewer_;
  FrameTimes times_;
  // On screen.
  struct Interactive;
  std::unique_ptr<Interactive> ui_;
};

// The frame figures with the session's, as JSON (frame ms p50/p99/max, first frame, viewer CPU, surface
// and mesh sizes, haptic ticks, FEM solves, servo placement); a figure not measured is null.
void write_view_summary(const std::string& file, const FrameTimes& times, const ViewFrame& frame,
                        const mesh::TetMesh& mesh, const SessionSummary& summary);
// The frame figures with the session's, one line, as `beatsim view` prints them.
void print_view_line(std::ostream& out, const FrameTimes& times, const SessionSummary& s);

// Waits for the runner's first surface and returns it.
SessionSnapshot first_snapshot(SessionRunner& runner);

// percentile q in [0, 1] of v; NaN when empty.
double percentile(std::vector<double> v, double q);

}  // namespace beatsim::session
