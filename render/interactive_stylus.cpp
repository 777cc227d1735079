// render/interactive_stylus.cpp
#include "render/interactive_stylus.hpp"

#include <cmath>
#include <stdexcept>

namespace beatsim::render {
namespace {
constexpr std::uint32_t kPaused = 1, kPaper = 2, kRoark = 4, kRecording = 8;
}

InteractiveStylus::InteractiveStylus(const Eigen::Vector3d& home, double step_mm,
                                     const Eigen::Vector3d& bounds_mm)
    : home_(home), bounds_(bounds_mm), step_(step_mm) {
  if (!home.allFinite() || !(step_mm > 0) || !std::isfinite(step_mm) || !bounds_mm.allFinite() ||
      !(bounds_mm.minCoeff() > 0))
    throw std::invalid_argument("interactive stylus: home must be finite, step and bounds > 0");
  store(home);
}

void InteractiveStylus::store(const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = p.cwiseMax(home_ - bounds_).cwiseMin(home_ + bounds_);
  // Seqlock write: odd while writing; readers retry when they saw an odd or changed count.
  seq_.fetch_add(1, std::memory_order_acq_rel);
  x_.store(c.x(), std::memory_order_relaxed);
  y_.store(c.y(), std::memory_order_relaxed);
  z_.store(c.z(), std::memory_order_relaxed);
  seq_.fetch_add(1, std::memory_order_release);
}

Eigen::Vector3d InteractiveStylus::position() const {
  while (true) {
    const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
    const Eigen::Vector3d p(x_.load(std::memory_order_relaxed), y_.load(std::memory_order_relaxed),
                            z_.load(std::memory_order_relaxed));
    std::atomic_thread_fence(std::memory_order_acquire);
    if ((s0 & 1u) == 0 && seq_.load(std::memory_order_relaxed) == s0) return p;
  }
}

StylusToggles InteractiveStylus::toggles() const {
  const std::uint32_t t = toggles_.load(std::memory_order_acquire);
  return {(t & kPaused) != 0, (t & kPaper) == 0, (t & kRoark) == 0, (t & kRecording) != 0};
}

void InteractiveStylus::move_by(const Eigen::Vector3d& d) {
  if (!d.allFinite()) return;  // never let a non-finite position out
  store(position() + d);
}

void InteractiveStylus::drag(const Eigen::Vector3d& right, const Eigen::Vector3d& up, double dx, double dy) {
  move_by(dx * right + dy * up);
}

void InteractiveStylus::set_button(bool pressed) {
  buttons_.store(pressed ? 1u : 0u, std::memory_order_release);
}

void InteractiveStylus::reset() {
  store(home_);
  set_button(false);
}

SessionKey InteractiveStylus::key(const std::string& k) {
  auto flip = [this](std::uint32_t bit) { toggles_.fetch_xor(bit, std::memory_order_acq_rel); };
  if (k == "Left") return move_by({-step_, 0, 0}), SessionKey::none;
  if (k == "Right") return move_by({step_, 0, 0}), SessionKey::none;
  if (k == "Up") return move_by({0, step_, 0}), SessionKey::none;
  if (k == "Down") return move_by({0, -step_, 0}), SessionKey::none;
  if (k == "Prior" || k == "a") return move_by({0, 0, step_}), SessionKey::none;
  if (k == "Next" || k == "z") return move_by({0, 0, -step_}), SessionKey::none;
  if (k == "space") return flip(kPaused), SessionKey::pause;
  if (k == "r") return reset(), SessionKey::reset;
  if (k == "c") return flip(kPaper), SessionKey::toggle_collision;
  if (k == "f") return flip(kRoark), SessionKey::toggle_force_model;
  if (k == "v") return flip(kRecording), SessionKey::record;
  if (k == "q" || k == "Escape") return SessionKey::quit;
  return SessionKey::none;
}

std::string InteractiveStylus::help() {
  return "arrows: stylus x/y | a/z or PageUp/PageDown: stylus up/down | Ctrl+drag: stylus in the view plane "
         "| "
         "space: pause | r: reset | c: paper/robust collision | f: FEM/Roark force | v: record | q: quit";
}

}  // namespace beatsim::render
