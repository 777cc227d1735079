#include "mesh/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/test_support.hpp"

namespace beatsim::mesh {
namespace {

using ::testing::HasSubstr;

TEST(Scene, BuiltinMembraneCarriesThePapersNumbers) {
  const Scene s = load_scene("membrane");
  EXPECT_EQ(s.kind, SceneKind::membrane);
  EXPECT_DOUBLE_EQ(s.material.E, 27.2);
  EXPECT_DOUBLE_EQ(s.material.nu, 0.45);
  EXPECT_DOUBLE_EQ(s.membrane.radius, 39.0);
  EXPECT_EQ(s.membrane.dots.size(), 31u);  // paper 5.1
  EXPECT_EQ(s.membrane.rim_nodes, 16);     // 31 + 16 = 47 (paper 4.2)
  EXPECT_TRUE(s.rig.is_absolute());
}

TEST(Scene, DotGridIsTheUniqueGridInsideTheDisc) {
  const auto dots = dot_grid(39, 15, 10);
  ASSERT_EQ(dots.size(), 31u);
  int at_centre = 0;
  for (const auto& d : dots) {
    EXPECT_LT(d.norm(), 39.0);
    EXPECT_NEAR(std::remainder(d.x(), 15.0), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(d.y(), 10.0), 0.0, 1e-12);
    at_centre += d.norm() < 1e-12;
  }
  EXPECT_EQ(at_centre, 1);
}

TEST(Scene, OverridesApplyAndAreValidated) {
  const Scene s = load_scene("membrane", {"material.E=5", "geometry.thickness=2"});
  EXPECT_DOUBLE_EQ(s.material.E, 5.0);
  EXPECT_DOUBLE_EQ(s.membrane.thickness, 2.0);
  EXPECT_THROW(load_scene("membrane", {"material.E=-1"}), SceneError);
  EXPECT_THROW(load_scene("membrane", {"material.Young=1"}), SceneError);
  EXPECT_THROW(load_scene("membrane", {"nonsense"}), SceneError);
}

TEST(Scene, HeartPatchLoads) {
  const Scene s = load_scene("heart_patch");
  EXPECT_EQ(s.kind, SceneKind::heart_patch);
  EXPECT_GT(s.heart.length, s.heart.width);
}

// Each bad input names the file and the key, and says what is wrong.
struct BadCase {
  std::string override_;
  std::string key;
  std::string problem;
};

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, NamesFileKeyAndProblem) {
  const BadCase& c = GetParam();
  try {
    load_scene("membrane", {c.override_});
    FAIL() << "accepted " << c.override_;
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("membrane.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("'" + c.key + "'"));
    EXPECT_THAT(e.what(), HasSubstr(c.problem));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Scene, BadScene,
    ::testing::Values(BadCase{"material.nu=0.5", "material.nu", "(-1, 0.5)"},
                      BadCase{"material.nu=-1", "material.nu", "(-1, 0.5)"},
                      BadCase{"material.E=0", "material.E", "positive"},
                      BadCase{"material.E=soft", "material.E", "expected a finite number"},
                      BadCase{"geometry.thickness=-1", "geometry.thickness", "positive"},
                      BadCase{"geometry.radius=0", "geometry.radius", "positive"},
                      BadCase{"geometry.dots.points=[[0,0],[40,0]]", "geometry.dots", "outside the disc"},
                      BadCase{"geometry.rim_nodes=2.5", "geometry.rim_nodes", "whole number"},
                      BadCase{"mesh.order=3", "mesh.order", "between 1 and 2"},
                      BadCase{"material.colour=red", "material.colour", "unknown key"},
                      BadCase{"kind=sphere", "kind", "expected 'membrane' or 'heart_patch'"}));

TEST(Scene, MissingKeyIsNamed) {
  const auto dir = test::scratch_dir("scene_missing");
  const auto file = dir / "no_E.yaml";
  std::ifstream in(assets_dir() / "scenes" / "membrane.yaml");
  std::ofstream out(file);
  for (std::string line; std::getline(in, line);)
    if (line.find("E: 27.2") == std::string::npos) out << line << "\n";
  out.close();
  try {
    load_scene(file.string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no_E.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("'material.E'"));
    EXPECT_THAT(e.what(), HasSubstr("missing"));
  }
}

TEST(Scene, UnreadableFilesAreNamed) {
  EXPECT_THROW(load_scene("/nonexistent/scene.yaml"), SceneError);
  const auto dir = test::scratch_dir("scene_bad_yaml");
  std::ofstream(dir / "broken.yaml") << "name: [unclosed\n";
  try {
    load_scene((dir / "broken.yaml").string());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("broken.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("not valid YAML"));
  }
}

}  // namespace
}  // namespace beatsim::mesh
