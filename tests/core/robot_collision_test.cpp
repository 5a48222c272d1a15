#include <catch2/catch.hpp>

#include <string>

#include "core/robot_collision.h"

using namespace kpmp;

namespace {
bool excluded(const std::vector<char>& m, const BodyTable& bodies, const std::string& a,
              const std::string& b) {
  const BodyId ia = bodies.find(a), ib = bodies.find(b);
  REQUIRE(ia >= 0);
  REQUIRE(ib >= 0);
  const std::size_t n = bodies.size();
  CHECK(m[static_cast<std::size_t>(ia) * n + static_cast<std::size_t>(ib)] ==
        m[static_cast<std::size_t>(ib) * n + static_cast<std::size_t>(ia)]);
  return m[static_cast<std::size_t>(ia) * n + static_cast<std::size_t>(ib)] != 0;
}
}  // namespace

TEST_CASE("robot self-collision rule: welded, jointed and gripper pairs never collide, others do",
          "[robot_collision]") {
  const SceneHandle scene =
      loadScene(std::string(KPMP_SOURCE_DIR) + "/configs/scenes/scenario1.yaml");
  const BodyTable bodies(*scene);
  const auto m = robotSelfCollisionExclusions(*scene, bodies);
  REQUIRE(m.size() == bodies.size() * bodies.size());
  // Joined by a joint.
  CHECK(excluded(m, bodies, "lwr_link_3", "lwr_link_4"));
  // lwr_link_7 and gripper_body are welded; lwr_link_6 is joined to that group by A7.
  CHECK(excluded(m, bodies, "lwr_link_7", "gripper_body"));
  CHECK(excluded(m, bodies, "lwr_link_6", "gripper_body"));
  // Inside the gripper: the two fingers, a finger and the flange.
  CHECK(excluded(m, bodies, "gripper_finger_left", "gripper_finger_right"));
  CHECK(excluded(m, bodies, "gripper_finger_left", "lwr_link_7"));
  // Non-adjacent links can collide.
  CHECK_FALSE(excluded(m, bodies, "lwr_link_2", "lwr_link_4"));
  CHECK_FALSE(excluded(m, bodies, "lwr_link_5", "gripper_finger_left"));
  // Pairs that are not both robot bodies are never in the matrix.
  CHECK_FALSE(excluded(m, bodies, "table", "lwr_link_5"));
  CHECK_FALSE(excluded(m, bodies, "blocker", "target"));
}
