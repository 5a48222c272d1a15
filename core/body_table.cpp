#include "core/body_table.h"

#include <algorithm>

namespace kpmp {

BodyTable::BodyTable(const SceneDescription& scene) {
  BodyInfo table;
  table.name = "table";
  table.role = BodyRole::Table;
  table.isStatic = true;
  bodies_.push_back(table);

  objectToBody_.assign(scene.objects.size(), -1);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& object = scene.objects[i];
    BodyInfo info;
    info.name = object.name;
    info.role = object.role;
    info.isStatic = object.role == BodyRole::Fixed;
    info.objectIndex = static_cast<int>(i);
    objectToBody_[i] = static_cast<BodyId>(bodies_.size());
    if (object.role == BodyRole::Target) target_ = objectToBody_[i];
    bodies_.push_back(info);
  }

  if (scene.robotModel) {
    const auto& links = scene.robotModel->links();
    linkToBody_.assign(links.size(), -1);
    for (std::size_t i = 0; i < links.size(); ++i) {
      if (links[i].isFrame()) continue;
      BodyInfo info;
      info.name = links[i].name;
      info.role = BodyRole::Robot;
      info.isStatic = static_cast<int>(i) == scene.robotModel->rootLink();
      info.linkIndex = static_cast<int>(i);
      linkToBody_[i] = static_cast<BodyId>(bodies_.size());
      bodies_.push_back(info);
    }
  }
}

BodyId BodyTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == name) return static_cast<BodyId>(i);
  return -1;
}

BodyId BodyTable::ofObject(int objectIndex) const {
  if (objectIndex < 0 || objectIndex >= static_cast<int>(objectToBody_.size())) return -1;
  return objectToBody_[static_cast<std::size_t>(objectIndex)];
}

BodyId BodyTable::ofLink(int linkIndex) const {
  if (linkIndex < 0 || linkIndex >= static_cast<int>(linkToBody_.size())) return -1;
  return linkToBody_[static_cast<std::size_t>(linkIndex)];
}

WorldState initialState(const SceneDescription& scene, const BodyTable& bodies) {
  WorldState s;
  s.bodies.resize(bodies.size());
  s.bodies[static_cast<std::size_t>(bodies.table())].pose = scene.table.pose;
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    s.bodies[static_cast<std::size_t>(bodies.ofObject(static_cast<int>(i)))].pose =
        scene.objects[i].pose;
  if (scene.robotModel) {
    const auto& robot = *scene.robotModel;
    s.q = scene.robot.initialJoints;
    s.q.resize(robot.dof(), 0.0);
    s.qd.assign(robot.dof(), 0.0);
    const double finger = robot.fingerPositionForOpening(scene.robot.gripperOpening);
    s.fingers.assign(robot.fingerJoints().size(), finger);
    s.fingersVel.assign(robot.fingerJoints().size(), 0.0);
    const auto poses = robot.linkPoses(scene.robot.basePose, s.q, finger);
    for (std::size_t link = 0; link < poses.size(); ++link) {
      const BodyId id = bodies.ofLink(static_cast<int>(link));
      if (id >= 0) s.bodies[static_cast<std::size_t>(id)].pose = poses[link];
    }
  }
  return s;
}

}  // namespace kpmp
