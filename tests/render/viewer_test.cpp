// The viewer rendered off screen (under xvfb-run): the mesh is where the camera looks, colours
// follow the field, dots and warnings show, updates change the picture, and a golden image.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "mesh/scene.hpp"
#include "render/boundary_surface.hpp"
#include "render/preview_mesh.hpp"
#include "render/viewer.hpp"
#include "tests/render/png_checks.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::render {
namespace {
namespace fs = std::filesystem;
using test::count_near;
using test::read_png;

const std::array<int, 3> kBackground{31, 33, 41};  // ViewerOptions' background (0.12, 0.13, 0.16)

bool reddish(const std::array<int, 3>& p) { return p[0] > 150 && p[1] < 110 && p[2] < 110; }
bool bluish(const std::array<int, 3>& p) { return p[2] > 150 && p[0] < 110; }

int count_if_in(const test::Rgb& img, bool (*pred)(const std::array<int, 3>&), int x0, int x1) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x) n += pred(img.at(x, y));
  return n;
}

struct Plate {
  mesh::TetMesh mesh = preview_mesh(mesh::load_scene("membrane"), 16, 16, 1);
  Surface surface = boundary_surface(mesh);
};

ViewerOptions small(int w = 320, int h = 240) {
  ViewerOptions o;
  o.offscreen = true;
  o.width = w;
  o.height = h;
  o.scalar_lo = 0;
  o.scalar_hi = 1;
  return o;
}

TEST(Viewer, ScreenshotShowsTheMeshWhereTheCameraLooks) {
  const fs::path dir = test::scratch_dir("viewer_basic");
  Plate p;
  Viewer v(p.surface, small());
  // High values on the +x half, low on the -x half.
  Eigen::VectorXd s(p.surface.vertices.rows());
  for (int i = 0; i < s.size(); ++i) s(i) = p.surface.vertices(i, 0) > 0 ? 1.0 : 0.0;
  v.set_surface(p.surface.vertices, s);
  v.screenshot(dir / "shot.png");
  const auto img = read_png(dir / "shot.png");
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  // Corners are background, the centre (where the camera looks) is the mesh.
  for (auto [x, y] : {std::pair{2, 2}, {317, 2}, {2, 237}})
    EXPECT_LE(test::distance(img.at(x, y), kBackground), 6) << x << "," << y;
  EXPECT_GT(test::distance(img.at(160, 120), kBackground), 60);
  const int not_bg = img.width * img.height - count_near(img, kBackground, 6);
  EXPECT_GT(not_bg, img.width * img.height / 5);
  // +x is drawn on the right: red there, blue on the left.
  EXPECT_GT(count_if_in(img, reddish, 160, 280), 20 * count_if_in(img, reddish, 0, 140) + 500);
  EXPECT_GT(count_if_in(img, bluish, 40, 160), 20 * count_if_in(img, bluish, 180, 270) + 500);
}

TEST(Viewer, UpdatesInPlaceChangeThePicture) {
  const fs::path dir = test::scratch_dir("viewer_update");
  Plate p;
  Viewer v(p.surface, small());
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(p.surface.vertices.rows());
  v.set_surface(p.surface.vertices, zero);
  v.render();
  v.screenshot(dir / "a.png");
  // Lift the surface 200 mm towards +z? Move it sideways out of the view instead, all red.
  Eigen::MatrixX3d moved = p.surface.vertices;
  moved.col(0).array() += 500;
  v.set_surface(moved, Eigen::VectorXd::Ones(zero.size()));
  v.render();
  v.screenshot(dir / "b.png");
  const auto a = read_png(dir / "a.png"), b = read_png(dir / "b.png");
  EXPECT_GT(count_if_in(a, bluish, 0, 320), 5000);
  EXPECT_LE(test::distance(b.at(160, 120), kBackground), 6);  // the surface left the view
  EXPECT_THROW(v.set_surface(moved.topRows(3), zero.head(3)), std::invalid_argument);
}

TEST(Viewer, DotsToolAndForceWarning) {
  const fs::path dir = test::scratch_dir("viewer_dots");
  Plate p;
  ViewerOptions o = small(480, 360);
  o.safe_force_N = 2.0;
  o.dot_radius_mm = 2.5;
  Viewer v(p.surface, o);
  v.set_surface(p.surface.vertices, Eigen::VectorXd::Constant(p.surface.vertices.rows(), 0.5));
  Eigen::MatrixX3d dots(5, 3);
  dots << 0, 0, 0.5, 15, 0, 0.5, -15, 0, 0.5, 0, 10, 0.5, 0, -10, 0.5;
  v.set_dots(dots, {1, 1, 0, 1, 1});
  ToolState t;
  t.visible = true;
  t.stylus = {0, 0, 5};
  t.proxy = {0, 0, 0};
  t.contact = true;
  t.force_N = {0, 0, 1.0};
  v.set_tool(t);
  EXPECT_FALSE(v.force_warning());
  v.screenshot(dir / "ok.png");
  const auto ok = read_png(dir / "ok.png");
  // The valid dot at x = +15 is white, the lost one at x = -15 red (image rows from the bottom).
  EXPECT_GT(count_near(ok, {247, 247, 247}, 60, 275, 163, 315, 203), 40);
  EXPECT_EQ(count_near(ok, {247, 247, 247}, 60, 165, 163, 205, 203), 0);
  int red_dot = 0;
  for (int y = 163; y < 203; ++y)
    for (int x = 165; x < 205; ++x) red_dot += reddish(ok.at(x, y));
  EXPECT_GT(red_dot, 40);
  t.force_N = {0, 0, 3.0};
  v.set_tool(t);
  EXPECT_TRUE(v.force_warning());
  v.render();
  v.screenshot(dir / "alarm.png");
  const auto alarm = read_png(dir / "alarm.png");
  // The red warning text in the top band, absent before.
  auto red_top = [](const test::Rgb& img) {
    int n = 0;
    for (int y = img.height - 60; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) n += img.at(x, y)[0] > 200 && img.at(x, y)[1] < 90;
    return n;
  };
  EXPECT_EQ(red_top(ok), 0);
  EXPECT_GT(red_top(alarm), 100);
  EXPECT_EQ(v.save_frame(dir / "frames", 7).filename(), "frame_000007.png");
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000007.png"));
}

// Golden image: produced once by this code (BEATSIM_UPDATE_GOLDEN=1 rewrites it) and committed
// as tests/render/golden/viewer_scene.png; compared per pixel with a tolerance, so driver-level
// rasterisation differences pass but a moved camera, lost actor or changed colour map does not.
TEST(Viewer, GoldenImage) {
  const fs::path dir = test::scratch_dir("viewer_golden");
  Plate p;
  Viewer v(p.surface, small(240, 180));
  Eigen::MatrixX3d pos = p.surface.vertices;
  Eigen::VectorXd s(pos.rows());
  for (int i = 0; i < pos.rows(); ++i) {
    const double r2 = pos(i, 0) * pos(i, 0) + pos(i, 1) * pos(i, 1);
    const double bump = 3 * std::exp(-r2 / 200);
    if (pos(i, 2) > -0.1) pos(i, 2) -= bump;
    s(i) = bump / 3;
  }
  v.set_surface(pos, s);
  v.set_tool({true, {0, 0, 2}, {0, 0, -3}, {0, 0, 0.8}, true});
  v.set_hud({30, 30, 1000, ""});
  v.screenshot(dir / "scene.png");
  const fs::path golden = test::source_dir() / "tests/render/golden/viewer_scene.png";
  if (std::getenv("BEATSIM_UPDATE_GOLDEN"))
    fs::copy_file(dir / "scene.png", golden, fs::copy_options::overwrite_existing);
  ASSERT_TRUE(fs::exists(golden)) << golden;
  const auto a = read_png(dir / "scene.png"), g = read_png(golden);
  ASSERT_EQ(a.width, g.width);
  ASSERT_EQ(a.height, g.height);
  int off = 0;
  for (size_t i = 0; i < a.px.size(); ++i) off += test::distance(a.px[i], g.px[i]) > 40;
  EXPECT_LT(off, static_cast<int>(a.px.size()) / 100) << off << " pixels differ from " << golden;
}

}  // namespace
}  // namespace beatsim::render

namespace beatsim::render {
namespace {

// The on-screen loop (an Xvfb window here): the timer drives tick() until it returns false.
TEST(Viewer, OnScreenLoopRunsTicksUntilStopped) {
  const mesh::TetMesh m = preview_mesh(mesh::load_scene("membrane"), 6, 6, 1);
  const Surface s = boundary_surface(m);
  ViewerOptions o;
  o.width = 200;
  o.height = 150;
  Viewer v(s, o);
  InteractiveStylus stylus({0, 0, 10}, 0.5, {50, 50, 50});
  int ticks = 0;
  v.run(
      &stylus,
      [&] {
        v.set_surface(s.vertices, Eigen::VectorXd::Constant(s.vertices.rows(), ticks));
        return ++ticks < 5;
      },
      nullptr, 0.01);
  EXPECT_EQ(ticks, 5);
  ViewerOptions off = o;
  off.offscreen = true;
  Viewer w(s, off);
  EXPECT_THROW(w.run(
                   nullptr, [] { return false; }, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace beatsim::render
