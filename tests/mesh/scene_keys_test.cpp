// `beatsim scene --keys` lists the validator's own table: every key a built-in scene gives (so the
// validator accepts it) is listed, and every listed key is read by the validator with the listed
// range (a value outside it is rejected naming the key, a value inside is accepted).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "mesh/scene.hpp"
#include "tests/support/test_support.hpp"

namespace beatsim::mesh {
namespace {

using ::testing::HasSubstr;

void leaf_keys(const YAML::Node& n, const std::string& prefix, std::set<std::string>& out) {
  if (!n.IsMap()) {
    out.insert(prefix);
    return;
  }
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    leaf_keys(kv.second, prefix.empty() ? k : prefix + "." + k, out);
  }
}

bool listed_for(const std::vector<SceneKey>& keys, const std::string& key, const std::string& kind) {
  for (const SceneKey& k : keys)
    if (k.key == key && (k.scenes == "all" || k.scenes == kind)) return true;
  return false;
}

TEST(SceneKeys, EveryKeyOfTheBuiltInScenesIsListed) {
  const std::vector<SceneKey> keys = scene_keys();
  for (const std::string kind : {"membrane", "heart_patch"}) {
    std::set<std::string> given;
    leaf_keys(YAML::LoadFile((assets_dir() / "scenes" / (kind + ".yaml")).string()), "", given);
    ASSERT_GT(given.size(), 10u);
    for (const std::string& key : given) EXPECT_TRUE(listed_for(keys, key, kind)) << kind << ": " << key;
  }
}

TEST(SceneKeys, EveryListedKeyIsReadWithItsListedRange) {
  const std::vector<SceneKey> keys = scene_keys();
  ASSERT_GT(keys.size(), 20u);
  for (const SceneKey& k : keys) {
    SCOPED_TRACE(k.key + " (" + k.scenes + ")");
    EXPECT_FALSE(k.about.empty());
    EXPECT_FALSE(k.default_value.empty());
    const std::string kind = k.scenes == "heart_patch" ? "heart_patch" : "membrane";
    std::string good, bad;
    if (k.allowed == "> 0") {
      good = k.default_value.substr(0, k.default_value.find(' ')), bad = "-1";
    } else if (k.allowed == ">= 0") {
      good = "0", bad = "-0.5";
    } else if (k.allowed.rfind("whole number ", 0) == 0) {
      const std::string range = k.allowed.substr(13);
      good = range.substr(0, range.find('.'));
      bad = std::to_string(std::stoi(range.substr(range.rfind('.') + 1)) + 1);
    } else if (k.allowed.front() == '(' || k.allowed.front() == '[') {
      const std::string lo = k.allowed.substr(1, k.allowed.find(',') - 1);
      const std::string hi =
          k.allowed.substr(k.allowed.find(',') + 2, k.allowed.size() - k.allowed.find(',') - 3);
      good = std::to_string((std::stod(lo) + std::stod(hi)) / 2);
      bad = std::to_string(std::stod(hi) + 1);
    } else if (k.key == "geometry.dots.points") {
      continue;  // in place of the pitches, so not as an override of the built-in scene: below
    } else if (k.key == "kind") {
      good = kind, bad = "sphere";
    } else if (k.key == "rig") {
      good = "../rigs/default.yaml", bad = "[1, 2]";
    } else {
      ASSERT_EQ(k.key, "name");
      good = "renamed", bad = "[1, 2]";
    }
    EXPECT_NO_THROW(load_scene(kind, {k.key + "=" + good})) << good;
    try {
      load_scene(kind, {k.key + "=" + bad});
      ADD_FAILURE() << k.key << "=" << bad << " was accepted";
    } catch (const SceneError& e) {
      const std::string named = k.key == "geometry.dots.points" ? "geometry.dots" : k.key;
      EXPECT_THAT(e.what(), HasSubstr("'" + named + "'"));
    }
  }
}

// geometry.dots.points replaces the pitches: a scene file that gives the list instead.
TEST(SceneKeys, DotPointsAreReadInPlaceOfThePitches) {
  YAML::Node root = YAML::LoadFile((assets_dir() / "scenes" / "membrane.yaml").string());
  root["geometry"]["dots"] = YAML::Load("{points: [[0, 0], [15, 0]]}");
  root["rig"] = (assets_dir() / "rigs" / "default.yaml").string();
  const std::filesystem::path file = test::scratch_dir("scene_keys") / "points.yaml";
  std::ofstream(file) << YAML::Dump(root);
  EXPECT_EQ(load_scene(file.string()).membrane.dots.size(), 2u);
  EXPECT_THROW(load_scene(file.string(), {"geometry.dots.points=[[0, 0], [100, 0]]"}), SceneError);
  // Both the list and the pitches: the pitches are not read, so they are unknown keys.
  EXPECT_THROW(load_scene("membrane", {"geometry.dots.points=[[0, 0]]"}), SceneError);
}

TEST(SceneKeys, AnUnlistedKeyIsRejected) {
  const std::vector<SceneKey> keys = scene_keys();
  EXPECT_FALSE(listed_for(keys, "material.G", "membrane"));
  EXPECT_THROW(load_scene("membrane", {"material.G=10"}), SceneError);
  // A key of the other kind is not accepted either.
  EXPECT_FALSE(listed_for(keys, "geometry.length", "membrane"));
  EXPECT_THROW(load_scene("membrane", {"geometry.length=10"}), SceneError);
}

}  // namespace
}  // namespace beatsim::mesh
