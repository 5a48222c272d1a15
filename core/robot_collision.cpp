#include "core/robot_collision.h"

namespace kpmp {

std::vector<char> robotSelfCollisionExclusions(const SceneDescription& scene,
                                               const BodyTable& bodies) {
  const std::size_t n = bodies.size();
  std::vector<char> excluded(n * n, 0);
  if (!scene.robotModel) return excluded;
  const RobotModel& robot = *scene.robotModel;
  const auto& links = robot.links();
  const auto& joints = robot.joints();

  // Links are stored parents first, so one pass assigns every rigid group.
  std::vector<int> group(links.size(), -1);
  int groups = 0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    const int pj = links[l].parentJoint;
    if (pj >= 0 && joints[static_cast<std::size_t>(pj)].type == JointType::Fixed)
      group[l] = group[static_cast<std::size_t>(joints[static_cast<std::size_t>(pj)].parentLink)];
    else
      group[l] = groups++;
  }
  std::vector<char> inGripper(static_cast<std::size_t>(groups), 0);
  if (!robot.armJoints().empty()) {
    const int last = joints[static_cast<std::size_t>(robot.armJoints().back())].childLink;
    inGripper[static_cast<std::size_t>(group[static_cast<std::size_t>(last)])] = 1;
    for (std::size_t l = 0; l < links.size(); ++l) {
      const int pj = links[l].parentJoint;
      if (pj < 0) continue;
      const int parent = joints[static_cast<std::size_t>(pj)].parentLink;
      if (inGripper[static_cast<std::size_t>(group[static_cast<std::size_t>(parent)])])
        inGripper[static_cast<std::size_t>(group[l])] = 1;
    }
  }
  auto joined = [&](int ga, int gb) {
    for (const Joint& j : joints) {
      const int p = group[static_cast<std::size_t>(j.parentLink)];
      const int c = group[static_cast<std::size_t>(j.childLink)];
      if ((p == ga && c == gb) || (p == gb && c == ga)) return true;
    }
    return false;
  };
  for (std::size_t a = 0; a < n; ++a) {
    const int la = bodies[static_cast<BodyId>(a)].linkIndex;
    if (la < 0) continue;
    for (std::size_t b = 0; b < n; ++b) {
      const int lb = bodies[static_cast<BodyId>(b)].linkIndex;
      if (lb < 0) continue;
      const int ga = group[static_cast<std::size_t>(la)], gb = group[static_cast<std::size_t>(lb)];
      const bool exclude = ga == gb || joined(ga, gb) ||
                           (inGripper[static_cast<std::size_t>(ga)] && inGripper[static_cast<std::size_t>(gb)]);
      excluded[a * n + b] = exclude ? 1 : 0;
    }
  }
  return excluded;
}

}  // namespace kpmp
