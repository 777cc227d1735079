// render/interactive_stylus.hpp
// A virtual stylus moved by mouse and keyboard, so a trainee without a PHANToM can run a session.
// Plain values only: the haptic engineer's Device interface wraps it (position + buttons, like
// CHAI3D's generic device); the viewer feeds it key presses and mouse drags. Thread-safe for one
// writer (the UI thread) and any number of readers (the 1 kHz loop): a seqlock, no locks, no
// allocation on read.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <string>

namespace beatsim::render {

// What a key asks the session to do (beyond moving the stylus, which the stylus does itself).
enum class SessionKey { none, pause, reset, toggle_collision, toggle_force_model, record, quit };

struct StylusToggles {
  bool paused = false;
  bool robust_collision = true;  // false: the paper's 47-node collision test
  bool fem_force = true;         // false: the paper's Roark force
  bool recording = false;
};

class InteractiveStylus {
 public:
  // home: start and reset position (mm); step_mm: one key press; bounds: |p - home| per axis.
  InteractiveStylus(const Eigen::Vector3d& home, double step_mm, const Eigen::Vector3d& bounds_mm);

  // Latest position (mm) and buttons (bit 0: primary, held while the mouse drags the stylus).
  Eigen::Vector3d position() const;
  std::uint32_t buttons() const { return buttons_.load(std::memory_order_acquire); }
  StylusToggles toggles() const;

  // Key bindings (VTK keysyms): Left/Right x, Down/Up y, Next(PageDown)/Prior(PageUp) or z/a for z,
  // space pause, r reset, c collision, f force model, v record, q/Escape quit. Unknown keys: none.
  SessionKey key(const std::string& keysym);
  // Mouse drag in the view plane: right, up are unit vectors of the camera (world), dx, dy the
  // drag in mm (the viewer converts pixels). Wheel: depth along the view direction.
  void drag(const Eigen::Vector3d& right, const Eigen::Vector3d& up, double dx_mm, double dy_mm);
  void move_by(const Eigen::Vector3d& delta_mm);
  void set_button(bool pressed);
  void reset();

  static std::string help();  // the key list, for --help and the heads-up display

 private:
  void store(const Eigen::Vector3d& p);
  Eigen::Vector3d home_, bounds_;
  double step_;
  mutable std::atomic<std::uint32_t> seq_{0};
  std::atomic<double> x_{0}, y_{0}, z_{0};
  std::atomic<std::uint32_t> buttons_{0};
  std::atomic<std::uint32_t> toggles_{0};
};

}  // namespace beatsim::render
