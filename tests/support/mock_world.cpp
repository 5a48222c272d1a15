#include "tests/support/mock_world.h"

#include <algorithm>
#include <cmath>

namespace kpmp::test {
namespace {

bool isDynamicObject(BodyRole role) {
  return role == BodyRole::Manipulatable || role == BodyRole::Target;
}

}  // namespace

MockWorld::MockWorld(SceneHandle scene, const PhysicsOptions& options)
    : scene_(std::move(scene)), options_(options), bodies_(*scene_) {
  const auto& robot = *scene_->robotModel;
  shapes_.resize(bodies_.size());
  for (std::size_t id = 0; id < bodies_.size(); ++id) {
    const BodyInfo& info = bodies_[static_cast<BodyId>(id)];
    if (info.objectIndex >= 0) {
      shapes_[id].shapes.push_back({scene_->objects[static_cast<std::size_t>(info.objectIndex)].shape, Pose()});
    } else if (info.linkIndex >= 0) {
      shapes_[id].shapes = robot.links()[static_cast<std::size_t>(info.linkIndex)].collisions;
    } else {
      shapes_[id].shapes.push_back({Shape::box(scene_->table.size), Pose()});
    }
  }
  // The gripper: the end-effector link's parent body and every finger link.
  tcpLink_ = robot.findLink(scene_->robot.endEffector);
  if (tcpLink_ < 0) throw Error("mock: unknown end effector '" + scene_->robot.endEffector + "'");
  for (int j : robot.fingerJoints()) {
    const Joint& joint = robot.joints()[static_cast<std::size_t>(j)];
    gripperBodies_.push_back(bodies_.ofLink(joint.childLink));
    const BodyId parent = bodies_.ofLink(joint.parentLink);
    if (std::find(gripperBodies_.begin(), gripperBodies_.end(), parent) == gripperBodies_.end())
      gripperBodies_.push_back(parent);
  }
  state_ = initialState(*scene_, bodies_);
  command_.assign(robot.dof(), 0.0);
  touching_.assign(bodies_.size() * bodies_.size(), 0);
}

void MockWorld::setState(const WorldState& state) {
  if (state.bodies.size() != bodies_.size() || state.q.size() != scene_->robotModel->dof())
    throw Error("mock: setState with a state of the wrong shape");
  if (!state.allFinite()) throw Error("mock: setState with a non-finite state");
  state_ = state;
  std::fill(command_.begin(), command_.end(), 0.0);
  contacts_.clear();
  std::fill(touching_.begin(), touching_.end(), 0);
  stepIndex_ = 0;
}

void MockWorld::setJointVelocityCommand(const std::vector<double>& qdot) {
  if (qdot.size() != command_.size()) throw Error("mock: command of the wrong size");
  for (double v : qdot)
    if (!std::isfinite(v)) throw Error("mock: non-finite command");
  command_ = qdot;
}

Box MockWorld::boundingBox(BodyId id, std::size_t shape) const {
  const CollisionShape& cs = shapes_[static_cast<std::size_t>(id)].shapes[shape];
  Box box;
  box.pose = state_.bodies[static_cast<std::size_t>(id)].pose * cs.origin;
  box.halfExtents = cs.shape.localHalfExtents();
  return box;
}

void MockWorld::updateRobotPoses() {
  const auto& robot = *scene_->robotModel;
  const double finger = state_.fingers.empty() ? 0.0 : state_.fingers.front();
  const auto poses = robot.linkPoses(scene_->robot.basePose, state_.q, finger);
  for (std::size_t link = 0; link < poses.size(); ++link) {
    const BodyId id = bodies_.ofLink(static_cast<int>(link));
    if (id >= 0) state_.bodies[static_cast<std::size_t>(id)].pose = poses[link];
  }
}

StepStatus MockWorld::step() {
  ++stepCount_;
  const double dt = options_.timeStep;
  for (double v : command_)
    if (std::abs(v) > options_.maxSpeed) return StepStatus::BlownUp;
  const Pose tcpBefore = endEffectorPose();
  std::vector<Pose> before(state_.bodies.size());
  for (std::size_t i = 0; i < before.size(); ++i) before[i] = state_.bodies[i].pose;

  for (std::size_t j = 0; j < state_.q.size(); ++j) {
    state_.q[j] += command_[j] * dt;
    state_.qd[j] = command_[j];
  }
  updateRobotPoses();
  const Pose tcpAfter = endEffectorPose();
  Vec3 push = tcpAfter.position - tcpBefore.position;
  push.z() = 0.0;

  // Planar push: objects the gripper now overlaps move with the TCP.
  for (std::size_t id = 0; id < bodies_.size(); ++id) {
    if (!isDynamicObject(bodies_[static_cast<BodyId>(id)].role)) continue;
    const Box objectBox = boundingBox(static_cast<BodyId>(id), 0);
    bool touched = false;
    for (BodyId g : gripperBodies_)
      for (std::size_t s = 0; s < shapes_[static_cast<std::size_t>(g)].shapes.size() && !touched; ++s)
        touched = boundingBox(g, s).overlaps(objectBox);
    if (touched) state_.bodies[id].pose.position += push;
  }
  state_.time += dt;
  if (hook_) hook_(state_, stepIndex_);
  ++stepIndex_;

  for (std::size_t i = 0; i < state_.bodies.size(); ++i) {
    auto& b = state_.bodies[i];
    b.twist.linear = (b.pose.position - before[i].position) / dt;
    b.twist.angular.setZero();
  }
  std::vector<char> previously = touching_;
  computeContacts(previously);
  if (!state_.allFinite()) return StepStatus::BlownUp;
  return StepStatus::Ok;
}

const std::vector<Contact>& MockWorld::detectContacts() {
  if (detectHook_) detectHook_(state_);
  // The touching flags are the last step's, which the next step compares against: keep them.
  const std::vector<char> touching = touching_;
  computeContacts(touching);
  touching_ = touching;
  return contacts_;
}

void MockWorld::computeContacts(const std::vector<char>& previouslyTouching) {
  contacts_.clear();
  std::fill(touching_.begin(), touching_.end(), 0);
  const std::size_t n = bodies_.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const BodyInfo& ia = bodies_[static_cast<BodyId>(a)];
      const BodyInfo& ib = bodies_[static_cast<BodyId>(b)];
      if (ia.isStatic && ib.isStatic) continue;
      if (ia.role == BodyRole::Robot && ib.role == BodyRole::Robot) continue;
      bool found = false;
      Box boxA, boxB;
      for (std::size_t sa = 0; sa < shapes_[a].shapes.size() && !found; ++sa) {
        for (std::size_t sb = 0; sb < shapes_[b].shapes.size() && !found; ++sb) {
          boxA = boundingBox(static_cast<BodyId>(a), sa);
          boxB = boundingBox(static_cast<BodyId>(b), sb);
          found = boxA.overlaps(boxB);
        }
      }
      if (!found) continue;
      Contact c;
      c.a = static_cast<BodyId>(a);
      c.b = static_cast<BodyId>(b);
      const Vec3 ea = boxA.aabbHalfExtents(), eb = boxB.aabbHalfExtents();
      const Vec3 lo = (boxA.pose.position - ea).cwiseMax(boxB.pose.position - eb);
      const Vec3 hi = (boxA.pose.position + ea).cwiseMin(boxB.pose.position + eb);
      c.position = 0.5 * (lo + hi);
      const Vec3 d = boxB.pose.position - boxA.pose.position;
      c.normal = d.norm() > 1e-12 ? Vec3(d.normalized()) : Vec3(Vec3::UnitZ());
      c.depth = 0.001;
      const bool robotObject = (ia.role == BodyRole::Robot) != (ib.role == BodyRole::Robot);
      if (robotObject) {
        touching_[a * n + b] = 1;
        if (!previouslyTouching[a * n + b]) {
          const std::size_t robotBody = ia.role == BodyRole::Robot ? a : b;
          const double speed = state_.bodies[robotBody].twist.linear.dot(c.normal);
          // Approach speed of the robot body towards the other body along the normal.
          c.normalVelocity = robotBody == a ? -speed : speed;
        }
      }
      contacts_.push_back(c);
    }
  }
}

Pose MockWorld::bodyPose(BodyId id) const {
  if (id < 0 || id >= static_cast<BodyId>(state_.bodies.size())) throw Error("mock: unknown body");
  return state_.bodies[static_cast<std::size_t>(id)].pose;
}

Pose MockWorld::endEffectorPose() const {
  const double finger = state_.fingers.empty() ? 0.0 : state_.fingers.front();
  Pose tcp = scene_->robotModel->linkPose(tcpLink_, scene_->robot.basePose, state_.q, finger);
  tcp.position += tcpOffset_;
  return tcp;
}

std::unique_ptr<IPhysicsWorld> MockWorld::clone() const {
  auto copy = std::make_unique<MockWorld>(*this);
  return copy;
}

EngineRegistry mockRegistry() { return mockRegistry(Vec3::Zero()); }

EngineRegistry mockRegistry(const Vec3& tcpOffset) {
  EngineRegistry registry;
  registry.add("mock", [tcpOffset](SceneHandle scene, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(std::move(scene), options);
    world->setEndEffectorOffset(tcpOffset);
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  return registry;
}

}  // namespace kpmp::test
