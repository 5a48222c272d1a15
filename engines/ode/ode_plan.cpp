#include "engines/ode/ode_plan.h"

#include <cmath>
#include <string>

namespace kpmp::ode_detail {
namespace {

Error planError(const SceneDescription& scene, const std::string& key, const std::string& message) {
  Diagnostic d;
  d.file = scene.sourcePath;
  d.key = key;
  d.message = "ode: " + message;
  return Error(d);
}

void checkOptions(const SceneDescription& scene, const PhysicsOptions& o) {
  if (!(std::isfinite(o.timeStep) && o.timeStep > 0.0 && o.timeStep <= 0.1))
    throw planError(scene, "physics.time_step",
                    "time step must be in (0, 0.1] s, got " + std::to_string(o.timeStep));
  if (!(std::isfinite(o.maxSpeed) && o.maxSpeed > 0.0))
    throw planError(scene, "physics.max_speed", "max speed must be positive");
  if (!(std::isfinite(o.motorGain) && o.motorGain > 0.0))
    throw planError(scene, "physics.motor_gain", "motor gain must be positive");
}

Mat3 skewSquared(const Vec3& d) {
  // Parallel-axis term: m (|d|^2 I - d d^T).
  return d.squaredNorm() * Mat3::Identity() - d * d.transpose();
}

}  // namespace

std::shared_ptr<const Plan> makePlan(SceneHandle sceneHandle, const PhysicsOptions& options) {
  if (!sceneHandle) throw Error("ode: no scene");
  const SceneDescription& scene = *sceneHandle;
  checkOptions(scene, options);
  if (!scene.robotModel) throw planError(scene, "robot", "the scene has no robot model");
  const RobotModel& robot = *scene.robotModel;

  auto plan = std::make_shared<Plan>(scene);
  plan->scene = sceneHandle;
  plan->options = options;
  const BodyTable& bodies = plan->bodies;
  plan->bodyMap.resize(bodies.size());
  plan->initial = initialState(scene, bodies);

  // Scene objects: dynamic ones are one group each, the body frame is the shape centre = COM.
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& object = scene.objects[i];
    const BodyId id = bodies.ofObject(static_cast<int>(i));
    if (object.role != BodyRole::Fixed) {
      if (!(object.mass > 0.0))
        throw planError(scene, "objects[" + std::to_string(i) + "].mass",
                        "a movable object needs a positive mass");
      GroupSpec g;
      g.primary = id;
      g.mass = object.mass;
      g.inertia = object.shape.inertia(object.mass);
      g.bodyPoseAtZero = object.pose;
      plan->bodyMap[static_cast<std::size_t>(id)] = {static_cast<int>(plan->groups.size()), Pose(),
                                                     true};
      plan->groups.push_back(g);
    }
  }

  // Robot: links joined by fixed joints share a group; every other joint starts a new one.
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  const std::vector<double> zeros(robot.dof(), 0.0);
  const std::vector<Pose> linkAtZero = robot.linkPoses(scene.robot.basePose, zeros, 0.0);
  std::vector<int> linkGroup(links.size(), -1);
  std::vector<int> groupRootLink;
  const int firstRobotGroup = static_cast<int>(plan->groups.size());
  for (std::size_t l = 0; l < links.size(); ++l) {
    const int pj = links[l].parentJoint;
    if (pj >= 0 && joints[static_cast<std::size_t>(pj)].type == JointType::Fixed) {
      linkGroup[l] =
          linkGroup[static_cast<std::size_t>(joints[static_cast<std::size_t>(pj)].parentLink)];
    } else {
      linkGroup[l] = static_cast<int>(plan->groups.size());
      GroupSpec g;
      g.isStatic = pj < 0;
      plan->groups.push_back(g);
      groupRootLink.push_back(static_cast<int>(l));
    }
  }

  // Group mass, COM and inertia, expressed in the group's root link frame.
  std::vector<Vec3> groupCom(plan->groups.size(), Vec3::Zero());
  for (int g = firstRobotGroup; g < static_cast<int>(plan->groups.size()); ++g) {
    GroupSpec& group = plan->groups[static_cast<std::size_t>(g)];
    const int rootLink = groupRootLink[static_cast<std::size_t>(g - firstRobotGroup)];
    const Pose rootInv = linkAtZero[static_cast<std::size_t>(rootLink)].inverse();
    double mass = 0.0;
    Vec3 moment = Vec3::Zero();
    for (std::size_t l = 0; l < links.size(); ++l) {
      if (linkGroup[l] != g || !links[l].inertial) continue;
      const Pose rel = (static_cast<int>(l) == rootLink) ? Pose() : rootInv * linkAtZero[l];
      const Inertial& in = *links[l].inertial;
      mass += in.mass;
      moment += in.mass * (rel * in.origin.position);
    }
    group.primary = bodies.ofLink(rootLink);
    if (group.isStatic) continue;
    if (!(mass > 0.0) || group.primary < 0)
      throw planError(scene, "robot.urdf",
                      "link '" + links[static_cast<std::size_t>(rootLink)].name +
                          "' moves but has no mass; ODE cannot simulate a massless body");
    const Vec3 com = moment / mass;
    Mat3 inertia = Mat3::Zero();
    for (std::size_t l = 0; l < links.size(); ++l) {
      if (linkGroup[l] != g || !links[l].inertial) continue;
      const Pose rel = (static_cast<int>(l) == rootLink) ? Pose() : rootInv * linkAtZero[l];
      const Inertial& in = *links[l].inertial;
      const Mat3 r = (rel.orientation * in.origin.orientation).toRotationMatrix();
      inertia +=
          r * in.inertia * r.transpose() + in.mass * skewSquared(rel * in.origin.position - com);
    }
    group.mass = mass;
    group.inertia = inertia;
    const Pose& rootPose = linkAtZero[static_cast<std::size_t>(rootLink)];
    group.bodyPoseAtZero = Pose(rootPose * com, rootPose.orientation);
    groupCom[static_cast<std::size_t>(g)] = com;
  }

  // Body map for the robot links (offset = link frame in the ODE body frame).
  for (std::size_t l = 0; l < links.size(); ++l) {
    const BodyId id = bodies.ofLink(static_cast<int>(l));
    if (id < 0) continue;
    const int g = linkGroup[l];
    const int rootLink = groupRootLink[static_cast<std::size_t>(g - firstRobotGroup)];
    BodyMap& map = plan->bodyMap[static_cast<std::size_t>(id)];
    map.group = g;
    map.primary = static_cast<int>(l) == rootLink;
    const Pose rel = map.primary
                         ? Pose()
                         : linkAtZero[static_cast<std::size_t>(rootLink)].inverse() * linkAtZero[l];
    map.offset = Pose(rel.position - groupCom[static_cast<std::size_t>(g)], rel.orientation);
    if (map.primary) map.offset.orientation = Quat::Identity();
  }

  // Geoms, in BodyTable order: table, objects, robot links.
  plan->geoms.push_back(
      {bodies.table(), Shape::box(scene.table.size), Pose(), scene.table.friction, 0.0});
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& object = scene.objects[i];
    plan->geoms.push_back({bodies.ofObject(static_cast<int>(i)), object.shape, Pose(),
                           object.friction, object.restitution});
  }
  for (std::size_t l = 0; l < links.size(); ++l) {
    const BodyId id = bodies.ofLink(static_cast<int>(l));
    if (id < 0) continue;
    for (const auto& c : links[l].collisions)
      plan->geoms.push_back({id, c.shape, c.origin, scene.robot.friction, 0.0});
  }

  // Joints.
  auto jointSpec = [&](int j) {
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    JointSpec s;
    s.modelJoint = j;
    s.parentGroup = linkGroup[static_cast<std::size_t>(joint.parentLink)];
    s.childGroup = linkGroup[static_cast<std::size_t>(joint.childLink)];
    const Pose frame = linkAtZero[static_cast<std::size_t>(joint.parentLink)] * joint.origin;
    s.anchor = frame.position;
    s.axis = (frame.orientation * joint.axis).normalized();
    s.limited = joint.type != JointType::Continuous && joint.limits.lower < joint.limits.upper;
    s.lower = joint.limits.lower;
    s.upper = joint.limits.upper;
    s.velocity = joint.limits.velocity;
    s.effort = joint.limits.effort;
    if (!(s.effort > 0.0))
      throw planError(scene, "robot.urdf", "joint '" + joint.name + "' has no effort limit");
    return s;
  };
  for (int j : robot.armJoints()) plan->arm.push_back(jointSpec(j));
  for (int j : robot.fingerJoints()) plan->fingers.push_back(jointSpec(j));
  plan->fingerTarget = robot.fingerPositionForOpening(scene.robot.gripperOpening);

  // Collision filter: a body never collides with itself, two static bodies never collide, links in
  // one group or joined by a joint never collide, and the gripper (the group of the last arm
  // joint's child and everything below it) does not collide with itself.
  const std::size_t n = bodies.size();
  plan->noCollide.assign(n * n, 0);
  auto groupOf = [&](BodyId id) { return plan->bodyMap[static_cast<std::size_t>(id)].group; };
  std::vector<char> inGripper(plan->groups.size(), 0);
  if (!robot.armJoints().empty()) {
    const int lastChild = joints[static_cast<std::size_t>(robot.armJoints().back())].childLink;
    inGripper[static_cast<std::size_t>(linkGroup[static_cast<std::size_t>(lastChild)])] = 1;
    for (std::size_t l = 0; l < links.size(); ++l) {  // parents first, so one pass suffices
      const int pj = links[l].parentJoint;
      if (pj < 0) continue;
      const int parentLink = joints[static_cast<std::size_t>(pj)].parentLink;
      if (inGripper[static_cast<std::size_t>(linkGroup[static_cast<std::size_t>(parentLink)])])
        inGripper[static_cast<std::size_t>(linkGroup[l])] = 1;
    }
  }
  auto joined = [&](int ga, int gb) {
    for (const auto& joint : joints) {
      const int p = linkGroup[static_cast<std::size_t>(joint.parentLink)];
      const int c = linkGroup[static_cast<std::size_t>(joint.childLink)];
      if ((p == ga && c == gb) || (p == gb && c == ga)) return true;
    }
    return false;
  };
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      const BodyId ia = static_cast<BodyId>(a), ib = static_cast<BodyId>(b);
      bool exclude = a == b;
      const int ga = groupOf(ia), gb = groupOf(ib);
      const bool staticA = ga < 0 || plan->groups[static_cast<std::size_t>(ga)].isStatic;
      const bool staticB = gb < 0 || plan->groups[static_cast<std::size_t>(gb)].isStatic;
      if (staticA && staticB) exclude = true;
      const bool robotA = bodies[ia].role == BodyRole::Robot,
                 robotB = bodies[ib].role == BodyRole::Robot;
      if (robotA && robotB) {
        if (ga == gb || joined(ga, gb)) exclude = true;
        if (inGripper[static_cast<std::size_t>(ga)] && inGripper[static_cast<std::size_t>(gb)])
          exclude = true;
      }
      plan->noCollide[a * n + b] = exclude ? 1 : 0;
    }
  }

  // End effector: the nearest ancestor with a body, through fixed joints only.
  int ee = robot.findLink(scene.robot.endEffector);
  if (ee < 0)
    throw planError(scene, "robot.end_effector",
                    "no link named '" + scene.robot.endEffector + "' in the URDF");
  Pose local;
  while (bodies.ofLink(ee) < 0) {
    const int pj = links[static_cast<std::size_t>(ee)].parentJoint;
    if (pj < 0 || joints[static_cast<std::size_t>(pj)].type != JointType::Fixed)
      throw planError(scene, "robot.end_effector",
                      "end-effector frame is not rigidly attached to a link with a body");
    local = joints[static_cast<std::size_t>(pj)].origin * local;
    ee = joints[static_cast<std::size_t>(pj)].parentLink;
  }
  plan->eeOwner = bodies.ofLink(ee);
  plan->eeLocal = local;
  return plan;
}

}  // namespace kpmp::ode_detail
