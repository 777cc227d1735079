// tests/vision/dot_looks_itest.cpp: the dot tracker on membranes it was not tuned on. The twin
// (its own ray caster, a reference field no estimator shares) renders dark and bright dots, lit
// by gradients, dimly and brightly, on other backgrounds and rings, with small and large dots; the
// tracker runs with its defaults (polarity auto). Floor: every dot in every frame, 3-D RMS <= 0.05 mm.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/vision/twin/test_util.hpp"
#include "vision/camera.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/twin/membrane.hpp"
#include "vision/twin/renderer.hpp"
#include "vision/twin/rig.hpp"

namespace beatsim::vision {
namespace {

struct Look {
  std::string name;
  bool dark = true;  // the dots' true polarity
  float dot = 0.08f, rubber = 0.85f, ring = 0.25f, background = 0.55f;
  double dot_mm = 3.0, ring_mm = 12.0;
  Lighting light;
};

Look named(const std::string& name) {
  Look l;
  l.name = name;
  return l;
}

std::vector<Look> looks() {
  std::vector<Look> v;
  v.push_back(named("dark dots on light rubber"));
  Look bright = named("bright dots on dark rubber");
  bright.dark = false;
  bright.dot = 0.92f;
  bright.rubber = 0.12f;
  bright.ring = 0.45f;
  bright.background = 0.3f;
  v.push_back(bright);
  Look g = named("dark dots, strong lighting gradient");
  g.light.gradient_x = 110;
  g.light.gradient_y = -80;
  v.push_back(g);
  Look gb = bright;
  gb.name = "bright dots, strong lighting gradient";
  gb.light.gradient_x = -90;
  gb.light.gradient_y = 90;
  v.push_back(gb);
  Look dim = named("dark dots, dim (a third of the light)");
  dim.light.gain = 0.33;
  v.push_back(dim);
  Look glare = bright;
  glare.name = "bright dots, overexposed (dots saturate)";
  glare.light.gain = 1.5;
  glare.light.offset = 25;
  v.push_back(glare);
  Look white = named("dark dots, no ring, white background");
  white.ring_mm = 0;
  white.background = 0.97f;
  v.push_back(white);
  Look black = named("dark dots, wide black ring");
  black.ring = 0.02f;
  black.ring_mm = 25;
  black.background = 0.7f;
  v.push_back(black);
  Look small = named("dark dots of 1.5 mm");
  small.dot_mm = 1.5;
  v.push_back(small);
  Look large = bright;
  large.name = "bright dots of 5 mm";
  large.dot_mm = 5;
  v.push_back(large);
  return v;
}

// The off-centre dome of the twin floors: zero at the clamped rim, with a small in-plane slide.
DisplacementField dome(double a, double depth) {
  return [=](double x, double y) {
    const double q = 1 - (x * x + y * y) / (a * a);
    const double bump = std::exp(-((x - 6) * (x - 6) + (y + 4) * (y + 4)) / 400);
    return Eigen::Vector3d(-0.02 * x * q, -0.02 * y * q, -depth * q * q * bump);
  };
}

TEST(DotLooks, EveryDotInEveryFrameWithinTheFloor) {
  const StereoRig rig = make_twin_rig({});
  Imaging im;
  im.supersample = 2;
  const TwinRenderer renderer(rig, im);
  const Rectifier rect(rig);
  int look_id = 0;
  for (const Look& look : looks()) {
    ++look_id;
    TwinMembrane m;
    m.dots = test::paper_dots();
    m.dot_albedo = look.dot;
    m.rubber_albedo = look.rubber;
    m.ring_albedo = look.ring;
    m.background_albedo = look.background;
    m.dot_diameter = look.dot_mm;
    m.ring_width = look.ring_mm;
    ASSERT_EQ(m.dots.size(), 31u);
    DotTracker tracker(rect, m.dots);
    double sum2 = 0, worst = 0;
    int n = 0, missing = 0;
    const int frames = 4;
    for (int f = 0; f < frames; ++f) {
      const double depth = 1.5 * f;
      m.displacement = depth == 0 ? DisplacementField{} : dome(m.radius, depth);
      const MembraneSurface surface(m);
      const std::uint64_t seed = static_cast<std::uint64_t>(100 * look_id + f);
      // The look's lighting, with a small change from frame to frame and camera to camera.
      const auto lit = [&](std::uint64_t s) {
        const Lighting j = jittered_lighting(0.03, s);
        Lighting l = look.light;
        l.gain *= j.gain;
        l.offset += j.offset;
        l.gradient_x += j.gradient_x;
        l.gradient_y += j.gradient_y;
        return l;
      };
      const StereoImages img = renderer.render(surface, seed, lit(2 * seed), lit(2 * seed + 1));
      const TrackedNodes& out = tracker.track(img.left, img.right);
      const auto truth = surface.dot_positions();
      ASSERT_EQ(out.points.size(), truth.size());
      int here = 0;
      for (std::size_t k = 0; k < truth.size(); ++k) {
        const TrackedPoint& p = out.points[k];
        if (!p.valid) continue;
        ++here;
        const double e = (p.world - truth[k]).norm();
        worst = std::max(worst, e);
        sum2 += e * e;
        ++n;
      }
      missing += static_cast<int>(truth.size()) - here;
      EXPECT_EQ(here, 31) << look.name << ", frame " << f;
    }
    EXPECT_EQ(tracker.polarity(), look.dark ? Polarity::dark : Polarity::bright) << look.name;
    ASSERT_GT(n, 0) << look.name << ": no dot tracked";
    const double rms = std::sqrt(sum2 / n);
    std::printf(
        "%-42s polarity %-6s (votes dark %2d, bright %2d): %3d of %3d tracked, 3-D rms %.4f mm, worst %.4f "
        "mm\n",
        look.name.c_str(), polarity_name(tracker.polarity()), tracker.polarity_choice().dark,
        tracker.polarity_choice().bright, n, n + missing, rms, worst);
    EXPECT_LE(rms, 0.05) << look.name;
  }
}

// A wide, strongly verged rig (160 mm baseline, 35 degrees of toe-in, the disc filling the view):
// the rectified images crop the rim dots, which the cameras see whole. Every dot must still be
// tracked (the tracker works in the images as recorded).
TEST(DotLooks, RimDotsThatRectificationWouldCropAreTracked) {
  TwinRigSpec spec;
  spec.baseline = 160;
  spec.lens_focal_mm = 9.5;
  const StereoRig rig = make_twin_rig(spec);
  Imaging im;
  im.supersample = 2;
  const TwinRenderer renderer(rig, im);
  const Rectifier rect(rig);
  TwinMembrane m;
  m.dots = test::paper_dots();
  // The precondition that makes this test mean something: some dots leave the rectified views.
  int cropped = 0;
  const double r_px = rect.focal() * 1.5 / 250;
  for (const Eigen::Vector2d& d : m.dots) {
    const Eigen::Vector3d X(d.x(), d.y(), 0);
    for (Side side : {Side::left, Side::right}) {
      const Camera& cam = side == Side::left ? rig.left : rig.right;
      const Eigen::Vector2d p = rect.to_rectified(
          side, project(cam, side == Side::left ? world_to_left(rig, X) : world_to_right(rig, X)));
      cropped += !(p.x() > r_px && p.y() > r_px && p.x() < rect.size().width - r_px &&
                   p.y() < rect.size().height - r_px);
    }
  }
  ASSERT_GT(cropped, 0) << "the rectified views contain every dot: this rig does not exercise the crop";
  DotTracker tracker(rect, m.dots);
  double sum2 = 0;
  int n = 0;
  for (int f = 0; f < 3; ++f) {
    // 1 mm per frame: a disparity change of about 3 px here, inside the 8 px frame-to-frame gate.
    m.displacement = f == 0 ? DisplacementField{} : dome(m.radius, 1.0 * f);
    const MembraneSurface surface(m);
    const StereoImages img = renderer.render(surface, 900 + static_cast<std::uint64_t>(f),
                                             jittered_lighting(0.03, 7 + 2 * static_cast<std::uint64_t>(f)),
                                             jittered_lighting(0.03, 8 + 2 * static_cast<std::uint64_t>(f)));
    const TrackedNodes& out = tracker.track(img.left, img.right);
    const auto truth = surface.dot_positions();
    int here = 0;
    for (std::size_t k = 0; k < truth.size(); ++k)
      if (out.points[k].valid) {
        ++here;
        sum2 += (out.points[k].world - truth[k]).squaredNorm();
        ++n;
      }
    EXPECT_EQ(here, 31) << "frame " << f;
    for (std::size_t k = 0; k < truth.size(); ++k)
      if (!out.points[k].valid)
        std::printf("  frame %d: dot %zu at (%.0f, %.0f) mm %s\n", f, k, m.dots[k].x(), m.dots[k].y(),
                    tracker.status()[k] == DotStatus::partial ? "flagged partial" : "lost");
  }
  ASSERT_GT(n, 0);
  const double rms = std::sqrt(sum2 / n);
  std::printf(
      "wide verged rig: %d dot positions outside the rectified views; %d of 93 tracked, 3-D rms %.4f mm\n",
      cropped, n, rms);
  EXPECT_LE(rms, 0.05);
}

}  // namespace
}  // namespace beatsim::vision
