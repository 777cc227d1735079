#include "haptic/collision.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace beatsim::haptic {

void GodObject::reset() {
  contact_ = Contact{};
  has_last_ = false;
}

void GodObject::walk(const Surface& s, const Eigen::Vector3d& x) {
  int f = contact_.triangle;
  int previous = -1;
  for (int step = 0; step < config_.max_walk; ++step) {
    const Eigen::Vector3i& t = s.triangles[f];
    const Eigen::Vector3d &a = s.positions[t[0]], &b = s.positions[t[1]], &c = s.positions[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.squaredNorm();
    const Eigen::Vector3d q = x - n * ((x - a).dot(n) / area2);  // projection on the face plane
    // Barycentric weights of q from signed sub-areas.
    const Eigen::Vector3d w((c - b).cross(q - b).dot(n) / area2, (a - c).cross(q - c).dot(n) / area2,
                            (b - a).cross(q - a).dot(n) / area2);
    int k = 0;
    w.minCoeff(&k);
    const int next = s.neighbors[f][k];
    if (w[k] >= 0 || next < 0 || next == previous) {
      contact_.triangle = f;
      if (w[k] >= 0) {
        contact_.bary = w;
        contact_.proxy = q;
      } else {  // boundary or a ridge between two faces: the closest point of this face
        contact_.proxy = closest_point_on_triangle(x, a, b, c, contact_.bary);
      }
      contact_.normal = n / std::sqrt(area2);
      return;
    }
    previous = f;
    f = next;
  }
  const Eigen::Vector3i& t = s.triangles[f];
  contact_.triangle = f;
  contact_.proxy =
      closest_point_on_triangle(x, s.positions[t[0]], s.positions[t[1]], s.positions[t[2]], contact_.bary);
  contact_.normal = face_normal(s, f);
}

const Contact& GodObject::update(const Surface& s, const Eigen::Vector3d& x) {
  if (!contact_.active) {
    SurfacePoint entry;
    if (has_last_) entry = first_crossing(s, last_, x);
    if (entry.triangle < 0) {
      const SurfacePoint near = closest_point(s, x, config_.entry_depth);
      if (near.triangle >= 0 && near.signed_distance < 0) entry = near;
    }
    if (entry.triangle >= 0) {
      contact_.active = true;
      contact_.triangle = entry.triangle;
    }
  }
  if (contact_.active) {
    walk(s, x);
    const double height = (x - contact_.proxy).dot(contact_.normal);
    if (height > 0) {
      contact_.active = false;
    } else {
      contact_.depth = -height;
    }
  }
  if (!contact_.active) {
    contact_.triangle = -1;
    contact_.proxy = x;
    contact_.depth = 0;
  }
  last_ = x;
  has_last_ = true;
  return contact_;
}

}  // namespace beatsim::haptic
