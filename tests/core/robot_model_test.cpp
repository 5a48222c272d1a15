#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "core/error.h"
#include "core/robot_model.h"

using namespace kpmp;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Hand-derived offsets of kuka_lwr_gripper.urdf (see the comment at the top of the URDF).
constexpr double kShoulder = 0.11 + 0.2005;         // A2 axis above the base
constexpr double kUpperArm = 0.2 + 0.2;             // A2 -> A4
constexpr double kForearm = 0.2 + 0.19;             // A4 -> A6
constexpr double kFlange = 0.078;                   // A6 -> flange
constexpr double kTcp = 0.073 + 0.001 + 0.075;  // flange -> TCP: body, clearance, finger length
constexpr double kWristToTcp = kFlange + kTcp;

std::string urdfPath() {
  return std::string(KPMP_SOURCE_DIR) + "/configs/robots/kuka_lwr_gripper.urdf";
}

const RobotModel& lwr() {
  static const std::shared_ptr<const RobotModel> model = RobotModel::loadUrdf(urdfPath());
  return *model;
}

std::vector<double> qDeg(std::initializer_list<double> degrees) {
  std::vector<double> q;
  for (double d : degrees) q.push_back(d * kDeg);
  return q;
}

Vec3 tcp(const std::vector<double>& q, const Pose& base = Pose()) {
  const RobotModel& m = lwr();
  return m.linkPose(m.findLink("gripper_tcp"), base, q).position;
}

Mat3 tcpRotation(const std::vector<double>& q) {
  const RobotModel& m = lwr();
  return m.linkPose(m.findLink("gripper_tcp"), Pose(), q).rotation();
}

bool near(const Vec3& a, const Vec3& b, double tol = 1e-12) { return (a - b).norm() <= tol; }

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("kpmp_robot_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

// Runs `load` and returns the single diagnostic it must throw.
template <class F>
Diagnostic expectError(F load) {
  try {
    load();
  } catch (const Error& e) {
    REQUIRE(e.diagnostics().size() == 1);
    return e.diagnostics().front();
  }
  FAIL("no kpmp::Error thrown");
  return {};
}

const char* kMinimalHead = R"(<?xml version="1.0"?>
<robot name="mini">
  <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
)";

}  // namespace

TEST_CASE("LWR URDF has 7 arm joints in order and 2 prismatic fingers", "[robot]") {
  const RobotModel& m = lwr();
  CHECK(m.name() == "kuka_lwr_gripper");
  CHECK(m.sourcePath() == urdfPath());
  REQUIRE(m.dof() == 7);
  for (int i = 0; i < 7; ++i) {
    const Joint& j = m.joints()[m.armJoints()[i]];
    CHECK(j.name == "lwr_joint_" + std::to_string(i + 1));
    CHECK(j.type == JointType::Revolute);
  }
  REQUIRE(m.fingerJoints().size() == 2);
  for (int f : m.fingerJoints()) CHECK(m.joints()[f].type == JointType::Prismatic);
  CHECK(m.findLink("gripper_tcp") >= 0);
  CHECK(m.links()[m.findLink("gripper_tcp")].isFrame());
  CHECK(m.findLink("no_such_link") == -1);
  CHECK(m.findJoint("lwr_joint_4") == m.armJoints()[3]);
  CHECK(m.rootLink() == 0);
  CHECK(m.links()[0].name == "lwr_base_link");
}

TEST_CASE("Links are stored parents first and joints index their child link", "[robot]") {
  const RobotModel& m = lwr();
  CHECK(m.links()[0].parentJoint == -1);
  for (std::size_t k = 1; k < m.links().size(); ++k) {
    const int j = m.links()[k].parentJoint;
    REQUIRE(j >= 0);
    CHECK(m.joints()[j].childLink == static_cast<int>(k));
    CHECK(m.joints()[j].parentLink < static_cast<int>(k));
  }
}

TEST_CASE("LWR URDF limits are read in SI units", "[robot]") {
  const RobotModel& m = lwr();
  const double limitDeg[7] = {170, 120, 170, 120, 170, 120, 170};
  const double velocityDeg[7] = {110, 110, 128, 128, 204, 184, 184};
  const double effort[7] = {176, 176, 100, 100, 100, 38, 38};
  const Vec3 axes[7] = {Vec3::UnitZ(), -Vec3::UnitY(), Vec3::UnitZ(), Vec3::UnitY(),
                        Vec3::UnitZ(), -Vec3::UnitY(), Vec3::UnitZ()};
  const double originZ[7] = {0.11, 0.2005, 0.2, 0.2, 0.2, 0.19, 0.078};
  for (int i = 0; i < 7; ++i) {
    INFO("joint " << i + 1);
    const Joint& j = m.joints()[m.armJoints()[i]];
    CHECK(j.limits.lower == Approx(-limitDeg[i] * kDeg).epsilon(1e-10));
    CHECK(j.limits.upper == Approx(limitDeg[i] * kDeg).epsilon(1e-10));
    CHECK(j.limits.velocity == Approx(velocityDeg[i] * kDeg).epsilon(1e-10));
    CHECK(j.limits.effort == effort[i]);
    CHECK(near(j.axis, axes[i]));
    CHECK(near(j.origin.position, Vec3(0, 0, originZ[i])));
  }
  for (int f : m.fingerJoints()) {
    const Joint& j = m.joints()[f];
    CHECK(j.limits.lower == 0.0);
    CHECK(j.limits.upper == 0.055);
    CHECK(j.limits.effort == 80.0);
  }
}

TEST_CASE("LWR masses and gripper geometry match the data sheet figures", "[robot]") {
  const RobotModel& m = lwr();
  const auto mass = [&](const char* link) {
    const Link& l = m.links()[m.findLink(link)];
    REQUIRE(l.inertial);
    return l.inertial->mass;
  };
  CHECK(mass("lwr_base_link") == 1.2);
  for (const char* l : {"lwr_link_1", "lwr_link_2", "lwr_link_3", "lwr_link_4"})
    CHECK(mass(l) == 2.3);
  CHECK(mass("lwr_link_5") == 1.6);
  CHECK(mass("lwr_link_6") == 1.5);
  CHECK(mass("lwr_link_7") == 0.1);
  CHECK(mass("gripper_body") == 1.0);
  CHECK(mass("gripper_finger_left") == 0.05);
  CHECK(mass("gripper_finger_right") == 0.05);

  const Link& body = m.links()[m.findLink("gripper_body")];
  REQUIRE(body.collisions.size() == 1);
  CHECK(body.collisions[0].shape.type == ShapeType::Box);
  CHECK(near(body.collisions[0].shape.size, Vec3(0.050, 0.146, 0.073)));
  const Link& finger = m.links()[m.findLink("gripper_finger_left")];
  REQUIRE(finger.collisions.size() == 1);
  CHECK(near(finger.collisions[0].shape.size, Vec3(0.020, 0.016, 0.075)));
  for (int k = 1; k <= 7; ++k) {
    const Link& l = m.links()[m.findLink("lwr_link_" + std::to_string(k))];
    REQUIRE(l.collisions.size() == 1);
    CHECK(l.collisions[0].shape.type == ShapeType::Cylinder);
    CHECK(l.collisions[0].shape.radius <= 0.07);
  }
}

TEST_CASE("Every inertia is positive definite and that of the link's solid collision shape",
          "[robot]") {
  const RobotModel& m = lwr();
  int withMass = 0;
  for (const Link& l : m.links()) {
    if (!l.inertial) continue;
    ++withMass;
    INFO(l.name);
    const Mat3& I = l.inertial->inertia;
    CHECK((I - I.transpose()).norm() == 0.0);
    const Vec3 eig = Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues();
    CHECK(eig.minCoeff() > 0.0);
    // Principal moments of a rigid body obey the triangle inequality.
    CHECK(eig[0] + eig[1] >= eig[2] * (1 - 1e-12));
    REQUIRE(l.collisions.size() == 1);
    const CollisionShape& c = l.collisions[0];
    const Mat3 expected = c.shape.inertia(l.inertial->mass);
    // The URDF stores 12 significant digits.
    CHECK((I - expected).norm() <= 1e-10 * expected.norm());
    CHECK(near(l.inertial->origin.position, c.origin.position));
  }
  CHECK(withMass == 11);  // base, 7 links, body, 2 fingers

  // The gripper body box, by the formula m/12 (b^2 + c^2).
  const Mat3& body = m.links()[m.findLink("gripper_body")].inertial->inertia;
  CHECK(body(0, 0) == Approx(1.0 / 12 * (0.146 * 0.146 + 0.073 * 0.073)));
  CHECK(body(1, 1) == Approx(1.0 / 12 * (0.050 * 0.050 + 0.073 * 0.073)));
  CHECK(body(2, 2) == Approx(1.0 / 12 * (0.050 * 0.050 + 0.146 * 0.146)));
}

TEST_CASE("FK zero pose: every link frame stacked straight up", "[robot][fk]") {
  const RobotModel& m = lwr();
  const std::vector<double> q(7, 0.0);
  const std::vector<Pose> poses = m.linkPoses(Pose(), q, 0.02);
  REQUIRE(poses.size() == m.links().size());
  const std::pair<const char*, Vec3> expected[] = {
      {"lwr_base_link", Vec3(0, 0, 0)},
      {"lwr_link_1", Vec3(0, 0, 0.11)},
      {"lwr_link_2", Vec3(0, 0, 0.3105)},
      {"lwr_link_3", Vec3(0, 0, 0.5105)},
      {"lwr_link_4", Vec3(0, 0, 0.7105)},
      {"lwr_link_5", Vec3(0, 0, 0.9105)},
      {"lwr_link_6", Vec3(0, 0, 1.1005)},
      {"lwr_link_7", Vec3(0, 0, 1.1785)},
      {"gripper_body", Vec3(0, 0, 1.1785)},
      {"gripper_finger_left", Vec3(0, 0.02, 1.2525)},
      {"gripper_finger_right", Vec3(0, -0.02, 1.2525)},
      {"gripper_tcp", Vec3(0, 0, 1.3275)},
  };
  REQUIRE(m.links().size() == std::size(expected));
  for (const auto& [name, position] : expected) {
    INFO(name);
    const int l = m.findLink(name);
    REQUIRE(l >= 0);
    CHECK(near(poses[l].position, position, 1e-12));
    CHECK(poses[l].orientation.angularDistance(Quat::Identity()) < 1e-12);
  }
  CHECK(tcp(q).z() == Approx(kShoulder + kUpperArm + kForearm + kWristToTcp));
}

TEST_CASE("FK single joints bend the arm in the hand-derived directions", "[robot][fk]") {
  // A2 turns about -y: +90 deg swings the arm from +z to -x around the shoulder.
  CHECK(near(tcp(qDeg({0, 90, 0, 0, 0, 0, 0})),
             Vec3(-(kUpperArm + kForearm + kWristToTcp), 0, kShoulder)));
  // The TCP approach axis (z) then points along -x, its x axis up.
  const Mat3 r = tcpRotation(qDeg({0, 90, 0, 0, 0, 0, 0}));
  CHECK(near(r.col(2), -Vec3::UnitX()));
  CHECK(near(r.col(0), Vec3::UnitZ()));
  // A4 turns about +y: +90 deg swings the forearm to +x around the elbow.
  CHECK(near(tcp(qDeg({0, 0, 0, 90, 0, 0, 0})),
             Vec3(kForearm + kWristToTcp, 0, kShoulder + kUpperArm)));
  // A6 turns about -y: +90 deg swings the hand to -x around the wrist.
  CHECK(near(tcp(qDeg({0, 0, 0, 0, 0, 90, 0})),
             Vec3(-kWristToTcp, 0, kShoulder + kUpperArm + kForearm)));
  // A1, A3, A5, A7 turn about the vertical arm axis: only the TCP's yaw changes.
  for (int axis : {0, 2, 4, 6}) {
    std::vector<double> q(7, 0.0);
    q[axis] = 30 * kDeg;
    INFO("joint " << axis + 1);
    CHECK(near(tcp(q), tcp(std::vector<double>(7, 0.0))));
    CHECK(near(tcpRotation(q).col(0), Vec3(std::cos(30 * kDeg), std::sin(30 * kDeg), 0)));
  }
}

TEST_CASE("FK joint combinations against hand-computed poses", "[robot][fk]") {
  // A2 and A4 both +90: the upper arm points -x, the forearm back up.
  CHECK(near(tcp(qDeg({0, 90, 0, 90, 0, 0, 0})),
             Vec3(-kUpperArm, 0, kShoulder + kForearm + kWristToTcp)));
  // A1 = 90 turns the A2 = 90 reach from -x to -y.
  CHECK(near(tcp(qDeg({90, 90, 0, 0, 0, 0, 0})),
             Vec3(0, -(kUpperArm + kForearm + kWristToTcp), kShoulder)));
  // A1 = 90 turns the A4 = 90 reach from +x to +y.
  CHECK(near(tcp(qDeg({90, 0, 0, 90, 0, 0, 0})),
             Vec3(0, kForearm + kWristToTcp, kShoulder + kUpperArm)));
  // A2 = 30, A4 = -60: upper arm at (-sin 30, cos 30), forearm turned by A4 - A2 = -90 relative
  // to vertical about +y, i.e. along -x; A1 = 45 then turns the whole plane.
  {
    const double planar = -kUpperArm * std::sin(30 * kDeg) - (kForearm + kWristToTcp);
    const double z = kShoulder + kUpperArm * std::cos(30 * kDeg);
    const double c = std::cos(45 * kDeg);
    CHECK(near(tcp(qDeg({45, 30, 0, -60, 0, 0, 0})), Vec3(planar * c, planar * c, z), 1e-12));
  }
  // A3 = 90 turns the A4 bend plane: A4 = +90 then reaches along +y instead of +x.
  CHECK(near(tcp(qDeg({0, 0, 90, 90, 0, 0, 0})),
             Vec3(0, kForearm + kWristToTcp, kShoulder + kUpperArm)));
  // A base pose moves and turns everything with it.
  const Pose base = Pose::fromXyzRpy(Vec3(1, 2, 0.5), Vec3(0, 0, kPi / 2));
  CHECK(near(tcp(qDeg({0, 90, 0, 0, 0, 0, 0}), base),
             Vec3(1, 2 - (kUpperArm + kForearm + kWristToTcp), 0.5 + kShoulder)));
}

TEST_CASE("FK fingers open along the TCP y axis, 2v apart", "[robot][fk]") {
  const RobotModel& m = lwr();
  const int left = m.findLink("gripper_finger_left");
  const int right = m.findLink("gripper_finger_right");
  const int tcpLink = m.findLink("gripper_tcp");
  // With A7 = 90 the TCP y axis points along world -x.
  const std::vector<double> q = qDeg({0, 0, 0, 0, 0, 0, 90});
  const std::vector<Pose> poses = m.linkPoses(Pose(), q, 0.03);
  CHECK(near(poses[tcpLink].rotation().col(1), -Vec3::UnitX()));
  CHECK(near(poses[left].position, Vec3(-0.03, 0, 1.2525)));
  CHECK(near(poses[right].position, Vec3(0.03, 0, 1.2525)));
  // The inner faces (finger frame y = 0 planes, boxes extend outwards) are 2v apart.
  for (int f : {left, right}) {
    const Link& link = m.links()[f];
    const double inner = link.collisions[0].origin.position.y();
    CHECK(std::abs(inner) == Approx(link.collisions[0].shape.size.y() / 2));
  }
  CHECK(m.fingerPositionForOpening(0.08) == Approx(0.04));
  CHECK(m.fingerPositionForOpening(0.0) == 0.0);
  CHECK(m.fingerPositionForOpening(0.5) == 0.055);
  CHECK(m.fingerPositionForOpening(-0.1) == 0.0);
}

TEST_CASE("linkPose agrees bit for bit with linkPoses", "[robot][fk]") {
  const RobotModel& m = lwr();
  const std::vector<double> q = {0.3, -1.1, 2.0, 1.7, -2.5, 0.9, -0.4};
  const Pose base = Pose::fromXyzRpy(Vec3(0.2, -0.1, 0.75), Vec3(0.01, -0.02, 1.3));
  const std::vector<Pose> all = m.linkPoses(base, q, 0.017);
  for (std::size_t l = 0; l < all.size(); ++l) {
    const Pose one = m.linkPose(static_cast<int>(l), base, q, 0.017);
    CHECK(one.position == all[l].position);
    CHECK(one.orientation.coeffs() == all[l].orientation.coeffs());
  }
  // Link lengths do not depend on the joint values.
  const int wrist = m.findLink("lwr_link_6");
  const int t = m.findLink("gripper_tcp");
  CHECK((all[t].position - all[wrist].position).norm() == Approx(kWristToTcp));
}

TEST_CASE("FK rejects a joint vector of the wrong length and a bad link index", "[robot][fk]") {
  const RobotModel& m = lwr();
  CHECK_THROWS_AS(m.linkPoses(Pose(), std::vector<double>(6, 0.0)), Error);
  CHECK_THROWS_AS(m.linkPose(0, Pose(), std::vector<double>(8, 0.0)), Error);
  CHECK_THROWS_AS(m.linkPose(99, Pose(), std::vector<double>(7, 0.0)), Error);
}

TEST_CASE("No two LWR links touch in the zero pose with the gripper open", "[robot]") {
  const RobotModel& m = lwr();
  const std::vector<Pose> poses = m.linkPoses(Pose(), std::vector<double>(7, 0.0), 0.01);
  std::vector<std::pair<int, Box>> boxes;
  for (std::size_t l = 0; l < m.links().size(); ++l)
    for (const CollisionShape& c : m.links()[l].collisions) {
      Box b;
      b.pose = poses[l] * c.origin;
      b.halfExtents = c.shape.localHalfExtents();
      boxes.push_back({static_cast<int>(l), b});
    }
  // Bounding boxes are conservative: if they are apart, the shapes are too.
  for (std::size_t a = 0; a < boxes.size(); ++a)
    for (std::size_t b = a + 1; b < boxes.size(); ++b) {
      INFO(m.links()[boxes[a].first].name << " vs " << m.links()[boxes[b].first].name);
      CHECK_FALSE(boxes[a].second.overlaps(boxes[b].second));
    }
}

TEST_CASE("A missing URDF file is an Error naming the file", "[robot][errors]") {
  const std::string path = "/nonexistent/dir/robot.urdf";
  const Diagnostic d = expectError([&] { RobotModel::loadUrdf(path); });
  CHECK(d.file == path);
  CHECK(d.key == "urdf");
  CHECK_THAT(d.message, Catch::Contains("cannot open"));
}

TEST_CASE("Malformed XML is an Error naming the file", "[robot][errors]") {
  const std::string path =
      writeTemp("malformed.urdf", "<robot name=\"x\"><link name=\"a\"></robot");
  const Diagnostic d = expectError([&] { RobotModel::loadUrdf(path); });
  CHECK(d.file == path);
  CHECK(d.key == "urdf");
  CHECK_THAT(d.message, Catch::Contains("not a valid URDF"));
  std::remove(path.c_str());
}

TEST_CASE("A URDF that is XML but not a robot is an Error naming the file", "[robot][errors]") {
  const Diagnostic d =
      expectError([&] { RobotModel::fromUrdfString("<notarobot/>", "inline.urdf"); });
  CHECK(d.file == "inline.urdf");
  CHECK_THAT(d.message, Catch::Contains("not a valid URDF"));
}

TEST_CASE("A URDF with a document type declaration is refused at its line, not as a file without a robot",
          "[robot][errors]") {
  const Diagnostic d = expectError([&] {
    RobotModel::fromUrdfString("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [ <!ENTITY m \"1.0\"> ]>\n<robot name=\"x\">\n"
                               "  <link name=\"a\"/>\n</robot>\n",
                               "inline.urdf");
  });
  CHECK(d.file == "inline.urdf");
  CHECK(d.line == 2);
  CHECK_THAT(d.message, Catch::Contains("<!DOCTYPE> declaration") && !Catch::Contains("robot' element"));
}

TEST_CASE("A mesh collision is an Error naming the file, the link and the mesh",
          "[robot][errors]") {
  const std::string xml =
      std::string(kMinimalHead) +
      R"(  <link name="arm"><collision><geometry><mesh filename="package://arm.stl"/>
  </geometry></collision></link>
</robot>)";
  const std::string path = writeTemp("mesh.urdf", xml);
  const Diagnostic d = expectError([&] { RobotModel::loadUrdf(path); });
  CHECK(d.file == path);
  CHECK(d.key == "urdf");
  CHECK_THAT(d.message, Catch::Contains("'arm'") && Catch::Contains("arm.stl"));
  std::remove(path.c_str());
}

TEST_CASE("Floating joints and negative masses are rejected", "[robot][errors]") {
  const std::string floating = R"(<robot name="f">
  <link name="a"/><link name="b"/>
  <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint>
</robot>)";
  CHECK_THAT(expectError([&] { RobotModel::fromUrdfString(floating, "f.urdf"); }).message,
             Catch::Contains("'free'"));
  const std::string negative = std::string(kMinimalHead) +
                               R"(  <link name="arm"><inertial><mass value="-1"/>
  <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>)";
  const Diagnostic d = expectError([&] { RobotModel::fromUrdfString(negative, "n.urdf"); });
  CHECK(d.file == "n.urdf");
  CHECK_THAT(d.message, Catch::Contains("'arm'") && Catch::Contains("mass"));
}

TEST_CASE("A small URDF parses: primitives, inertial frame, sphere", "[robot]") {
  const std::string xml = std::string(kMinimalHead) +
                          R"(  <link name="arm">
    <inertial><origin xyz="0 0 0.2" rpy="0 0 1.5707963267948966"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0.01" ixz="0.02" iyy="0.2" iyz="0.03" izz="0.3"/></inertial>
    <collision><origin xyz="0 0 0.3"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
</robot>)";
  const auto m = RobotModel::fromUrdfString(xml, "mini.urdf");
  REQUIRE(m->links().size() == 2);
  REQUIRE(m->dof() == 1);
  CHECK(m->fingerJoints().empty());
  CHECK_THROWS_AS(m->fingerPositionForOpening(0.05), Error);
  const Link& arm = m->links()[1];
  REQUIRE(arm.inertial);
  CHECK(arm.inertial->mass == 2.0);
  CHECK(near(arm.inertial->origin.position, Vec3(0, 0, 0.2)));
  CHECK(near(arm.inertial->origin.rpy(), Vec3(0, 0, kPi / 2), 1e-12));
  Mat3 expected;
  expected << 0.1, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.3;
  CHECK(arm.inertial->inertia == expected);
  REQUIRE(arm.collisions.size() == 1);
  CHECK(arm.collisions[0].shape.type == ShapeType::Sphere);
  CHECK(arm.collisions[0].shape.radius == 0.05);
  // The sphere is 0.3 above the arm frame, which is 0.1 above the base: at q = 1 it still sits
  // on the (vertical) joint axis.
  const Pose p = m->linkPose(1, Pose(), {1.0});
  CHECK(near(p * arm.collisions[0].origin.position, Vec3(0, 0, 0.4)));
}

TEST_CASE("URDFs no engine can simulate are rejected at the link or joint's line", "[robot]") {
  // A two-link arm; each case breaks one thing.
  auto urdf = [](const std::string& childInertial, const std::string& origin) {
    return "<robot name='r'>\n"
           "  <link name='base'><inertial><mass value='1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>\n"
           "  <joint name='j1' type='revolute'>\n"
           "    <parent link='base'/><child link='arm'/><origin xyz='" + origin + "'/><axis xyz='0 0 1'/>\n"
           "    <limit lower='-1' upper='1' velocity='1' effort='1'/>\n"
           "  </joint>\n"
           "  <link name='arm'>" + childInertial + "</link>\n"
           "</robot>\n";
  };
  const std::string good = "<inertial><mass value='1'/><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial>";
  CHECK_NOTHROW(kpmp::RobotModel::fromUrdfString(urdf(good, "0 0 0.1"), "r.urdf"));
  auto lineOf = [](const std::string& xml) {
    try {
      kpmp::RobotModel::fromUrdfString(xml, "r.urdf");
    } catch (const kpmp::Error& e) {
      return e.diagnostics().front().line;
    }
    return -1;
  };
  CHECK(lineOf(urdf("", "0 0 0.1")) == 7);  // a moving link without mass
  CHECK(lineOf(urdf("<inertial><mass value='1'/><inertia ixx='-1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial>",
                    "0 0 0.1")) == 7);      // an inertia that is not positive semi-definite
  CHECK(lineOf(urdf(good, "0 0 1e300")) == 3);  // a joint offset far beyond any robot
  // An element urdfdom cannot parse: it logs an error and goes on without it (an <inertial>
  // without <mass> left the link massless). Refused at the link, with urdfdom's reason only.
  auto messageOf = [](const std::string& xml) {
    try {
      kpmp::RobotModel::fromUrdfString(xml, "r.urdf");
    } catch (const kpmp::Error& e) {
      return e.diagnostics().front().message;
    }
    return std::string();
  };
  const std::string massless = "<inertial><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial>";
  CHECK(lineOf(urdf(massless, "0 0 0.1")) == 7);
  CHECK_THAT(messageOf(urdf(massless, "0 0 0.1")),
             Catch::Contains("mass element") && Catch::Contains("Link [arm]") && !Catch::Contains("link.cpp"));
  CHECK(lineOf(urdf("<inertial><mass value='1'/></inertial>", "0 0 0.1")) == 7);  // no <inertia>
  // Masses and inertias the engines cannot integrate: ODE aborted on 1e-20 kg or 1e-20 kg m^2
  // (exit 134), blew up at 1e12 kg, and refused a zero inertia naming no file.
  auto inertial = [](const char* mass, const char* moment) {
    return std::string("<inertial><mass value='") + mass + "'/><inertia ixx='" + moment + "' iyy='" + moment +
           "' izz='" + moment + "' ixy='0' ixz='0' iyz='0'/></inertial>";
  };
  CHECK(lineOf(urdf(inertial("1e-20", "0.1"), "0 0 0.1")) == 7);
  CHECK(lineOf(urdf(inertial("1e12", "0.1"), "0 0 0.1")) == 7);
  CHECK(lineOf(urdf(inertial("1", "1e-20"), "0 0 0.1")) == 7);
  CHECK(lineOf(urdf(inertial("1", "0"), "0 0 0.1")) == 7);
  CHECK_THAT(messageOf(urdf(inertial("1", "0"), "0 0 0.1")), Catch::Contains("principal moment"));
  CHECK(lineOf(urdf(inertial("0.001", "1e-9"), "0 0 0.1")) == -1);  // a gram, the smallest allowed
  // 1e30 kg m^2 on 1 kg passed every check and blew Bullet up at the first push: a moment is at
  // most the mass at 10 m.
  CHECK(lineOf(urdf(inertial("1", "1e30"), "0 0 0.1")) == 7);
  CHECK_THAT(messageOf(urdf(inertial("1", "1e30"), "0 0 0.1")), Catch::Contains("units of <inertia>"));
  CHECK(lineOf(urdf(inertial("1", "100"), "0 0 0.1")) == -1);  // 10 m, the largest allowed
  // Names are printed and written to plans: a control character (written as a character
  // reference) is refused at its element's line.
  {
    std::string xml = urdf(good, "0 0 0.1");
    xml.replace(xml.find("name='arm'>"), 11, "name='ar&#27;[31mm'>");
    xml.replace(xml.find("child link='arm'"), 16, "child link='ar&#27;[31mm'");
    CHECK(lineOf(xml) == 7);
    CHECK_THAT(messageOf(xml), Catch::Contains("control character U+001B"));
    std::string joint = urdf(good, "0 0 0.1");
    joint.replace(joint.find("name='j1'"), 9, "name='j&#10;1'");
    CHECK(lineOf(joint) == 3);
  }
  // A moving joint with a zero effort or velocity limit (URDF's default for a left-out one):
  // ODE and Bullet refused it only when a world was built, so kpmp check passed it.
  auto withLimit = [&](const std::string& limit) {
    std::string xml = urdf(good, "0 0 0.1");
    const std::string stock = "velocity='1' effort='1'";
    xml.replace(xml.find(stock), stock.size(), limit);
    return xml;
  };
  CHECK(lineOf(withLimit("velocity='1' effort='0'")) == 3);
  CHECK(lineOf(withLimit("velocity='0' effort='1'")) == 3);
  // A limit far beyond any arm's (1e30) blew the engines' solvers up at the first command.
  CHECK(lineOf(withLimit("velocity='1e30' effort='1'")) == 3);
  CHECK(lineOf(withLimit("velocity='1' effort='1e30'")) == 3);
  CHECK_THAT(messageOf(withLimit("velocity='1e30' effort='1'")), Catch::Contains("a velocity limit of 1e+30"));
  CHECK(lineOf(withLimit("velocity='100' effort='100000'")) == -1);  // the largest allowed
  // An exported tensor rounded to 5 digits (a thin rod turned 45 deg): its smallest principal
  // moment comes out at -1e-7, rounding, not a bad inertia.
  CHECK(lineOf(urdf("<inertial><mass value='1'/><inertia ixx='0.00294' iyy='0.0010416' izz='0.0010416' ixy='0' ixz='0' iyz='0.0010417'/></inertial>",
                    "0 0 0.1")) == -1);
}

TEST_CASE("a prismatic joint with arm joints below it is rejected at its line, continuous joints load",
          "[robot][errors]") {
  // Prismatic joints are the fingers; an arm continuing below one would lose a control joint.
  auto urdf = [](const std::string& first, const std::string& second) {
    const std::string inertial =
        "<inertial><mass value='1'/><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial>";
    return "<robot name='r'>\n"
           "  <link name='base'>" + inertial + "</link>\n"
           "  <joint name='j1' type='" + first + "'>\n"
           "    <parent link='base'/><child link='a'/><origin xyz='0 0 0.1'/><axis xyz='0 0 1'/>\n"
           "    <limit lower='-1' upper='1' velocity='1' effort='1'/>\n"
           "  </joint>\n"
           "  <link name='a'>" + inertial + "</link>\n"
           "  <joint name='j2' type='" + second + "'>\n"
           "    <parent link='a'/><child link='b'/><origin xyz='0 0 0.1'/><axis xyz='0 0 1'/>\n"
           "    <limit lower='-1' upper='1' velocity='1' effort='1'/>\n"
           "  </joint>\n"
           "  <link name='b'>" + inertial + "</link>\n"
           "</robot>\n";
  };
  try {
    kpmp::RobotModel::fromUrdfString(urdf("prismatic", "revolute"), "r.urdf");
    FAIL("a prismatic joint inside the arm was accepted");
  } catch (const kpmp::Error& e) {
    CHECK(e.diagnostics().front().line == 3);
    CHECK_THAT(e.diagnostics().front().message, Catch::Contains("'j1' is prismatic") && Catch::Contains("'j2'"));
  }
  const auto fingers = kpmp::RobotModel::fromUrdfString(urdf("revolute", "prismatic"), "r.urdf");
  CHECK(fingers->armJoints().size() == 1);
  CHECK(fingers->fingerJoints().size() == 1);
  const auto continuous = kpmp::RobotModel::fromUrdfString(urdf("continuous", "revolute"), "r.urdf");
  CHECK(continuous->armJoints().size() == 2);
}

TEST_CASE("a chain of joints that loops back is rejected at a link on it, not loaded as the root alone",
          "[robot][errors]") {
  // lwr_joint_1 hung below lwr_link_3: links 1-3 each have a parent joint, so urdfdom's root is
  // the base link alone and the arm dropped out of the model.
  std::ifstream in(urdfPath());
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string parent = "<parent link=\"lwr_base_link\"/>";
  const auto at = xml.find(parent);
  REQUIRE(at != std::string::npos);
  xml.replace(at, parent.size(), "<parent link=\"lwr_link_3\"/>");
  const Diagnostic d = expectError([&] { RobotModel::fromUrdfString(xml, "cycle.urdf"); });
  CHECK(d.file == "cycle.urdf");
  CHECK(d.line > 0);
  CHECK_THAT(d.message, Catch::Contains("not below the root link 'lwr_base_link'") && Catch::Contains("cycle"));
}
