// haptic/modes.hpp
// The two run-time switches of the servo loop (the viewer's `c` and `f` keys, `beatsim session
// --collision --force`): which collision test finds the contact, and which force law renders it.
// Both are read by the loop once per tick from an atomic (HapticPipeline::set_collision).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace beatsim::haptic {

enum class CollisionMode : std::uint8_t {
  robust,  // the god-object proxy on the triangle surface (haptic/collision.hpp)
  paper,   // the paper's section 4.2: 3 nearest of the 47 nodes, angle sum 2 pi +- eps
};

enum class ForceSource : std::uint8_t {
  fem,    // the Norton-equivalent local model of the 30 Hz FEM solve
  roark,  // the closed-form oracle, paper eq. 4.1, linearised at the contact point by the model stage
};

inline const char* to_string(CollisionMode m) { return m == CollisionMode::paper ? "paper" : "robust"; }
inline const char* to_string(ForceSource f) { return f == ForceSource::roark ? "roark" : "fem"; }

// option: the option or key being parsed, for the message.
inline CollisionMode parse_collision(std::string_view text, std::string_view option = "--collision") {
  if (text == "robust") return CollisionMode::robust;
  if (text == "paper") return CollisionMode::paper;
  throw std::invalid_argument(std::string(option) + " '" + std::string(text) + "': expected paper or robust");
}
inline ForceSource parse_force_source(std::string_view text, std::string_view option = "--force") {
  if (text == "fem") return ForceSource::fem;
  if (text == "roark") return ForceSource::roark;
  throw std::invalid_argument(std::string(option) + " '" + std::string(text) + "': expected fem or roark");
}

}  // namespace beatsim::haptic
