// haptic/collision.hpp
// The robust default collision: a god-object proxy (Zilles & Salisbury 1995) on the triangle
// surface. Free, the proxy is the stylus. Contact starts when the stylus path crosses a face from
// its front, or when the surface (moved by a refresh) is found over the stylus within entry_depth.
// In contact the proxy stays on the surface: each tick it walks from its face across edges towards
// the projection of the stylus (so it slides, but never jumps to another sheet, however deep the
// stylus goes), and contact ends only when the stylus is back in front of the proxy's face.
// Nothing is allocated.
#pragma once

#include "haptic/surface.hpp"

namespace beatsim::haptic {

struct ProxyConfig {
  double entry_depth = 2.0;  // mm; a stylus this far behind a face it did not cross is in contact
  int max_walk = 64;         // face steps per tick
};

struct Contact {
  bool active = false;
  int triangle = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  Eigen::Vector3d proxy = Eigen::Vector3d::Zero();    // on the surface in contact, else the stylus
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit normal of the proxy's face
  double depth = 0;                                   // mm behind the proxy's face, >= 0
};

class GodObject {
 public:
  explicit GodObject(ProxyConfig config = {}) : config_(config) {}
  // One servo tick with the stylus at x on the given surface.
  const Contact& update(const Surface& surface, const Eigen::Vector3d& x);
  const Contact& contact() const { return contact_; }
  void reset();

 private:
  void walk(const Surface& surface, const Eigen::Vector3d& x);
  ProxyConfig config_;
  Contact contact_;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  bool has_last_ = false;
};

}  // namespace beatsim::haptic
