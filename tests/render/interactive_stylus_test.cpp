// The keyboard/mouse stylus: keys move it by the step within bounds, toggles flip, reset returns
// home, and a reader thread never sees a torn or out-of-bounds position.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "render/interactive_stylus.hpp"

namespace beatsim::render {
namespace {

TEST(InteractiveStylus, KeysMoveAndToggle) {
  InteractiveStylus s({0, 0, 5}, 0.5, {10, 10, 10});
  EXPECT_EQ(s.key("Right"), SessionKey::none);
  s.key("Right");
  s.key("Up");
  s.key("z");
  EXPECT_TRUE(s.position().isApprox(Eigen::Vector3d(1.0, 0.5, 4.5)));
  EXPECT_TRUE(s.toggles().fem_force);
  EXPECT_EQ(s.key("f"), SessionKey::toggle_force_model);
  EXPECT_FALSE(s.toggles().fem_force);
  EXPECT_TRUE(s.toggles().robust_collision);  // the session's default
  EXPECT_EQ(s.key("c"), SessionKey::toggle_collision);
  EXPECT_FALSE(s.toggles().robust_collision);
  EXPECT_EQ(s.key("space"), SessionKey::pause);
  EXPECT_TRUE(s.toggles().paused);
  EXPECT_EQ(s.key("v"), SessionKey::record);
  EXPECT_TRUE(s.toggles().recording);
  EXPECT_EQ(s.key("r"), SessionKey::reset);
  EXPECT_TRUE(s.position().isApprox(Eigen::Vector3d(0, 0, 5)));
  EXPECT_EQ(s.key("q"), SessionKey::quit);
  EXPECT_EQ(s.key("F13"), SessionKey::none);
}

TEST(InteractiveStylus, BoundsAndDrag) {
  InteractiveStylus s({0, 0, 0}, 1, {2, 3, 4});
  for (int i = 0; i < 10; ++i) s.key("Left");
  EXPECT_DOUBLE_EQ(s.position().x(), -2);
  s.drag(Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), 1.5, -2.5);
  EXPECT_TRUE(s.position().isApprox(Eigen::Vector3d(-2, 1.5, -2.5)));
  s.move_by({NAN, 0, 0});
  EXPECT_TRUE(s.position().allFinite());
  s.set_button(true);
  EXPECT_EQ(s.buttons(), 1u);
  EXPECT_THROW(InteractiveStylus({0, 0, 0}, 0, {1, 1, 1}), std::invalid_argument);
}

TEST(InteractiveStylus, ReaderSeesConsistentPositions) {
  // The writer keeps x = y = z; a torn read would break the equality.
  InteractiveStylus s({0, 0, 0}, 1, {1e9, 1e9, 1e9});
  std::atomic<bool> stop{false};
  std::atomic<long> bad{0}, reads{0};
  std::thread reader([&] {
    while (!stop.load()) {
      const Eigen::Vector3d p = s.position();
      bad += (p.x() != p.y() || p.y() != p.z());
      ++reads;
    }
  });
  // Writes start once the reader runs (under load it may start after 200 000 moves are done).
  while (reads.load() == 0) std::this_thread::yield();
  const long before = reads.load();
  for (int i = 0; i < 200000; ++i) s.move_by({1, 1, 1});
  while (reads.load() < before + 1000) std::this_thread::yield();  // some reads overlap the writes' end
  stop = true;
  reader.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_GT(reads.load(), 0);
}

}  // namespace
}  // namespace beatsim::render
