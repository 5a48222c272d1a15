#include "core/robot_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <cstring>

#include <Eigen/Eigenvalues>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "core/decimal.h"
#include "core/error.h"
#include "core/input_file.h"

namespace kpmp {
namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message, int line = 0) {
  Diagnostic d;
  d.file = file;
  d.line = line;
  d.key = "urdf";
  d.message = message;
  throw Error(std::move(d));
}

// `xml` with comments and <transmission> blocks blanked out (newlines kept), so a joint named in
// a transmission or a commented-out element is not taken for the element itself.
std::string elementsOnly(std::string xml) {
  auto blank = [&xml](const std::string& open, const std::string& close) {
    for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at)) {
      std::size_t end = xml.find(close, at);
      end = end == std::string::npos ? xml.size() : end + close.size();
      for (std::size_t i = at; i < end; ++i)
        if (xml[i] != '\n') xml[i] = ' ';
      at = end;
    }
  };
  blank("<!--", "-->");
  blank("<transmission", "</transmission>");
  return xml;
}

// urdfdom keeps no line numbers: the line of `<tag ... name="NAME"` in the text, or 0. With
// `prefix`, of the first such element whose name starts with NAME (a name written with a
// character reference, &#27;, is matched by its part before it).
int elementLine(const std::string& raw, const std::string& tag, const std::string& name, bool prefix = false) {
  const std::string xml = elementsOnly(raw);
  for (std::size_t at = xml.find("<" + tag); at != std::string::npos; at = xml.find("<" + tag, at + 1)) {
    const std::size_t end = xml.find('>', at);
    const std::string element = xml.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const std::string close = prefix ? "" : "\"", closeSingle = prefix ? "" : "'";
    if (element.find("name=\"" + name + close) != std::string::npos ||
        element.find("name='" + name + closeSingle) != std::string::npos)
      return 1 + static_cast<int>(std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  }
  return 0;
}

// Joint offsets beyond this (m) are a typo or garbage, not a robot: the engines lose all
// precision at such distances.
constexpr double kMaxJointOffset = 100.0;

// A link a joint moves, with the links fixed to it: a gram (a sensor bracket) to 10 t (an
// industrial arm's base axis); its own largest principal moment at least that of a 1 g, 1 cm part.
constexpr double kMinMovingLinkMass = 1e-3;
constexpr double kMaxMovingLinkMass = 1e4;
constexpr double kMinMovingLinkInertia = 1e-9;
// m: a link's radius of gyration (sqrt(moment / mass)) beyond this is a unit error, not a part.
constexpr double kMaxInertiaRadius = 10.0;

// The line of the element whose name holds a control character (written there as &#NN; or raw).
int nameLine(const std::string& xml, const std::string& tag, const std::string& name) {
  if (const int line = elementLine(xml, tag, name)) return line;
  std::size_t clean = 0;
  while (clean < name.size() && static_cast<unsigned char>(name[clean]) >= 0x20 && name[clean] != 0x7F) ++clean;
  return elementLine(xml, tag, name.substr(0, clean), true);
}

// A name with its control characters shown as '?', for the message that refuses it.
std::string printableName(std::string name) {
  for (char& c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
  return name;
}

// urdfdom reports why it rejected a file only through console_bridge. While we parse, collect
// those messages so the Error can carry them; on success, pass warnings on to whoever was
// listening before. console_bridge's handler is process-global, hence the lock.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    messages.push_back({text, level, filename ? filename : "", line});
  }
  struct Message {
    std::string text;
    console_bridge::LogLevel level;
    std::string filename;
    int line;
  };
  std::vector<Message> messages;

  std::string errors(console_bridge::LogLevel least = console_bridge::CONSOLE_BRIDGE_LOG_WARN) const {
    std::string out;
    for (const auto& m : messages) {
      if (m.level < least) continue;
      if (!out.empty()) out += "; ";
      out += m.text;
    }
    return out;
  }

  bool hasErrors() const {
    for (const auto& m : messages)
      if (m.level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return true;
    return false;
  }

  // urdfdom names the element it failed on as "Link [NAME]" or "joint [NAME]": the line of the
  // first such element in `xml`, or 0.
  int elementLine(const std::string& xml) const {
    for (const auto& m : messages) {
      std::string lower = m.text;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
      for (const char* tag : {"link", "joint"}) {
        const std::size_t at = lower.find(std::string(tag) + " [");
        if (at == std::string::npos) continue;
        const std::size_t open = at + std::strlen(tag) + 2;
        const std::size_t close = m.text.find(']', open);
        if (close == std::string::npos) continue;
        if (int line = kpmp::elementLine(xml, tag, m.text.substr(open, close - open))) return line;
      }
    }
    return 0;
  }
};

std::mutex& consoleMutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr parseCapturing(const std::string& xml, const std::string& file) {
  // urdfdom's XML parser does not read document type declarations: with one, every file failed
  // as "Could not find the 'robot' element", which named the wrong problem.
  if (const auto doctype = xml.find("<!DOCTYPE"); doctype != std::string::npos)
    fail(file,
         "a <!DOCTYPE> declaration (and the entities it declares) is not supported in a URDF: write the text in place",
         1 + static_cast<int>(std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(doctype), '\n')));
  std::lock_guard<std::mutex> lock(consoleMutex());
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  CapturingHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  console_bridge::useOutputHandler(previous);
  if (!model) {
    std::string why = capture.errors();
    if (!thrown.empty()) why += (why.empty() ? "" : "; ") + thrown;
    fail(file, "not a valid URDF" + (why.empty() ? std::string() : ": " + why), capture.elementLine(xml));
  }
  // urdfdom logs an element it could not parse as an error and goes on without it: a link whose
  // <inertial> lacks its <mass> keeps mass 0 and vanishes from the dynamics. That is a bad file.
  if (capture.hasErrors())
    fail(file, "not a valid URDF: " + capture.errors(console_bridge::CONSOLE_BRIDGE_LOG_ERROR),
         capture.elementLine(xml));
  if (previous) {
    for (const auto& m : capture.messages)
      if (m.level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
        previous->log(file + ": " + m.text, m.level, m.filename.c_str(), m.line);
  }
  return model;
}

Pose toPose(const urdf::Pose& p) {
  Quat q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  q.normalize();
  return Pose(Vec3(p.position.x, p.position.y, p.position.z), q);
}

bool finitePose(const Pose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite();
}

JointType toJointType(const urdf::Joint& j, const std::string& file) {
  switch (j.type) {
    case urdf::Joint::FIXED:
      return JointType::Fixed;
    case urdf::Joint::REVOLUTE:
      return JointType::Revolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::Continuous;
    case urdf::Joint::PRISMATIC:
      return JointType::Prismatic;
    default:
      fail(file, "joint '" + j.name +
                     "' has a type kpmp cannot simulate (floating or planar); use fixed, "
                     "revolute, continuous or prismatic");
  }
}

Shape toShape(const urdf::Geometry& g, const std::string& link, const std::string& file) {
  const auto positive = [&](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0.0))
      fail(file, "link '" + link + "': collision " + what +
                     " must be a positive finite number, got " + std::to_string(v));
  };
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      positive(b.dim.x, "box size x");
      positive(b.dim.y, "box size y");
      positive(b.dim.z, "box size z");
      return Shape::box(Vec3(b.dim.x, b.dim.y, b.dim.z));
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      positive(c.radius, "cylinder radius");
      positive(c.length, "cylinder length");
      return Shape::cylinder(c.radius, c.length);
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(g);
      positive(s.radius, "sphere radius");
      return Shape::sphere(s.radius);
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      fail(file, "link '" + link + "' has a mesh collision geometry ('" + m.filename +
                     "'); kpmp simulates only box, cylinder and sphere primitives");
    }
  }
  fail(file, "link '" + link + "' has an unknown collision geometry type");
}

}  // namespace

std::shared_ptr<const RobotModel> RobotModel::loadUrdf(const std::string& path) {
  std::error_code dirEc;
  if (std::filesystem::is_directory(path, dirEc)) fail(path, "'" + path + "' is a directory, not a URDF file");
  if (const std::string problem = inputFileProblem(path); !problem.empty() && problem != "does not exist")
    fail(path, "URDF file '" + path + "' " + problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open URDF file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot read URDF file '" + path + "'");
  auto model = fromUrdfString(text.str(), path);
  return model;
}

std::shared_ptr<const RobotModel> RobotModel::fromUrdfString(const std::string& xml,
                                                             const std::string& sourceName) {
  const urdf::ModelInterfaceSharedPtr urdfModel = parseCapturing(xml, sourceName);
  const urdf::LinkConstSharedPtr root = urdfModel->getRoot();
  if (!root) fail(sourceName, "URDF has no root link");
  // An arm with a gripper has tens of links; the checks below walk the chain above each joint, so
  // a generated file with a hundred thousand links kept `kpmp check` busy for minutes.
  if (urdfModel->links_.size() > kMaxLinks)
    fail(sourceName, "the URDF has " + std::to_string(urdfModel->links_.size()) + " links; kpmp loads robots of at most " +
                         std::to_string(kMaxLinks) + " (an arm and its gripper have tens)");

  std::shared_ptr<RobotModel> model(new RobotModel());
  model->name_ = urdfModel->getName();
  model->sourcePath_ = sourceName;

  // Depth-first order from the root: every link comes after its parent, and links_[k + 1] is the
  // child of joints_[k]. urdfdom keeps each link's children sorted by joint name, so the order is
  // deterministic.
  struct Entry {
    urdf::LinkConstSharedPtr link;
    urdf::JointConstSharedPtr joint;  // null for the root
  };
  std::vector<Entry> order;
  std::vector<Entry> stack{{root, nullptr}};
  while (!stack.empty()) {
    Entry e = stack.back();
    stack.pop_back();
    order.push_back(e);
    // Push children in reverse so they are visited in urdfdom's order.
    for (auto it = e.link->child_joints.rbegin(); it != e.link->child_joints.rend(); ++it) {
      const urdf::LinkConstSharedPtr child = urdfModel->getLink((*it)->child_link_name);
      if (!child) fail(sourceName, "joint '" + (*it)->name + "' names a missing child link");
      stack.push_back({child, *it});
    }
  }
  // urdfdom takes the one link without a parent joint as the root: links on a cycle of joints
  // all have a parent, so they are silently left out of the tree below it.
  if (order.size() != urdfModel->links_.size()) {
    std::set<std::string> reached;
    for (const Entry& e : order) reached.insert(e.link->name);
    for (const auto& [name, link] : urdfModel->links_) {
      if (reached.count(name)) continue;
      fail(sourceName,
           "link '" + name + "' is not below the root link '" + root->name +
               "': its chain of parent joints is a cycle (or a joint's parent names a link below its child)",
           elementLine(xml, "link", name));
    }
  }

  for (const Entry& e : order) {
    const urdf::Link& ul = *e.link;
    Link link;
    link.name = ul.name;
    // Link and joint names are printed (kpmp check's body table, errors) and written to plans.
    if (const std::string bad = controlCharacterProblem(ul.name); !bad.empty())
      fail(sourceName, "the name of link '" + printableName(ul.name) + "' " + bad, nameLine(xml, "link", ul.name));
    if (e.joint) {
      const urdf::Joint& uj = *e.joint;
      Joint joint;
      joint.name = uj.name;
      if (const std::string bad = controlCharacterProblem(uj.name); !bad.empty())
        fail(sourceName, "the name of joint '" + printableName(uj.name) + "' " + bad, nameLine(xml, "joint", uj.name));
      joint.type = toJointType(uj, sourceName);
      joint.parentLink = model->findLink(uj.parent_link_name);
      if (joint.parentLink < 0)
        fail(sourceName, "joint '" + uj.name + "' names a missing parent link");
      joint.childLink = static_cast<int>(model->links_.size());
      joint.origin = toPose(uj.parent_to_joint_origin_transform);
      if (!finitePose(joint.origin))
        fail(sourceName, "joint '" + uj.name + "': origin has a non-finite number", elementLine(xml, "joint", uj.name));
      if (joint.origin.position.cwiseAbs().maxCoeff() > kMaxJointOffset) {
        std::ostringstream m;
        m << "joint '" << uj.name << "': origin xyz (" << joint.origin.position.transpose()
          << ") m is beyond " << kMaxJointOffset << " m from its parent link";
        fail(sourceName, m.str(), elementLine(xml, "joint", uj.name));
      }
      joint.axis = Vec3(uj.axis.x, uj.axis.y, uj.axis.z);
      if (joint.type != JointType::Fixed) {
        const double n = joint.axis.norm();
        if (!std::isfinite(n) || n < 1e-9)
          fail(sourceName, "joint '" + uj.name + "' has a zero or non-finite axis");
        joint.axis /= n;
      }
      if (uj.limits && joint.type != JointType::Fixed) {
        joint.limits.lower = uj.limits->lower;
        joint.limits.upper = uj.limits->upper;
        joint.limits.velocity = uj.limits->velocity;
        joint.limits.effort = uj.limits->effort;
      }
      if (joint.type == JointType::Continuous) {
        // URDF ignores position limits on continuous joints.
        joint.limits.lower = -std::numeric_limits<double>::infinity();
        joint.limits.upper = std::numeric_limits<double>::infinity();
      }
      const JointLimits& l = joint.limits;
      if ((joint.type == JointType::Revolute || joint.type == JointType::Prismatic) &&
          (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower > l.upper))
        fail(sourceName, "joint '" + uj.name + "' has invalid position limits [" +
                             std::to_string(l.lower) + ", " + std::to_string(l.upper) + "]");
      if (!(std::isfinite(l.velocity) && l.velocity >= 0.0 && std::isfinite(l.effort) &&
            l.effort >= 0.0))
        fail(sourceName,
             "joint '" + uj.name + "' has a negative or non-finite velocity or effort limit");
      // A motor far beyond any arm's (1e30 rad/s passed as a limit) blows the engines' solvers up
      // at the first command: refused as a unit slip.
      if (joint.type != JointType::Fixed && (l.velocity > kMaxJointVelocity || l.effort > kMaxJointEffort))
        fail(sourceName,
             "joint '" + uj.name + "' has " + (l.velocity > kMaxJointVelocity ? "a velocity" : "an effort") +
                 " limit of " + formatGeneral(l.velocity > kMaxJointVelocity ? l.velocity : l.effort) +
                 "; kpmp drives joints of at most " + formatGeneral(kMaxJointVelocity) + " rad/s (m/s) and " +
                 formatGeneral(kMaxJointEffort) + " N m (N)",
             elementLine(xml, "joint", uj.name));
      // Both engines drive a moving joint by a velocity motor of at most its effort: zero (URDF's
      // default when a limit is left out) would be a joint that never moves.
      if (joint.type != JointType::Fixed && !(l.effort > 0.0 && l.velocity > 0.0))
        fail(sourceName,
             "joint '" + uj.name + "' has a zero " + (l.effort > 0.0 ? "velocity" : "effort") +
                 " limit; kpmp drives every moving joint by a velocity motor within <limit effort=... velocity=...>",
             elementLine(xml, "joint", uj.name));
      link.parentJoint = static_cast<int>(model->joints_.size());
      if (joint.type == JointType::Revolute || joint.type == JointType::Continuous) {
        // Prismatic joints are the gripper's fingers: one with the arm continuing below it would
        // be held open as a finger and drop out of the control space.
        for (int l = joint.parentLink; l >= 0 && model->links_[static_cast<std::size_t>(l)].parentJoint >= 0;) {
          const Joint& above = model->joints_[static_cast<std::size_t>(model->links_[static_cast<std::size_t>(l)].parentJoint)];
          if (above.type == JointType::Prismatic)
            fail(sourceName,
                 "joint '" + above.name + "' is prismatic but the arm joint '" + uj.name +
                     "' follows it; kpmp takes prismatic joints as the gripper's fingers, so the arm's joints must be "
                     "revolute or continuous",
                 elementLine(xml, "joint", above.name));
          l = above.parentLink;
        }
        model->armJoints_.push_back(link.parentJoint);
      }
      else if (joint.type == JointType::Prismatic)
        model->fingerJoints_.push_back(link.parentJoint);
      model->joints_.push_back(std::move(joint));
    }
    if (ul.inertial) {
      const urdf::Inertial& ui = *ul.inertial;
      Inertial inertial;
      inertial.mass = ui.mass;
      inertial.origin = toPose(ui.origin);
      inertial.inertia << ui.ixx, ui.ixy, ui.ixz,  //
          ui.ixy, ui.iyy, ui.iyz,                  //
          ui.ixz, ui.iyz, ui.izz;
      if (!std::isfinite(inertial.mass) || inertial.mass < 0.0)
        fail(sourceName, "link '" + ul.name + "': mass must be finite and not negative, got " +
                             std::to_string(inertial.mass));
      if (!inertial.inertia.allFinite() || !finitePose(inertial.origin))
        fail(sourceName, "link '" + ul.name + "': inertial has a non-finite number", elementLine(xml, "link", ul.name));
      if (inertial.mass > 0.0) {
        // A physical inertia tensor is positive semi-definite; engines reject or explode on others.
        const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertial.inertia);
        const Vec3 moments = eig.eigenvalues();
        // Relative tolerance: exported URDFs round their tensors to a few digits, which can
        // leave a principal moment of a thin link slightly negative.
        if (moments.minCoeff() < -1e-4 * std::max(moments.cwiseAbs().maxCoeff(), 1e-12)) {
          std::ostringstream m;
          m << "link '" << ul.name << "': inertia is not positive semi-definite (principal moments "
            << moments.x() << ", " << moments.y() << ", " << moments.z() << " kg m^2)";
          fail(sourceName, m.str(), elementLine(xml, "link", ul.name));
        }
        // No part of a robot has a moment beyond its mass at 10 m from its centre: 1e30 kg m^2
        // on a 1 kg link passed and blew Bullet up at the first push.
        if (moments.maxCoeff() > kMaxInertiaRadius * kMaxInertiaRadius * inertial.mass) {
          std::ostringstream m;
          m << "link '" << ul.name << "': a principal moment of inertia of " << moments.maxCoeff() << " kg m^2 for "
            << inertial.mass << " kg is its mass at " << std::sqrt(moments.maxCoeff() / inertial.mass)
            << " m from its centre; kpmp accepts up to " << kMaxInertiaRadius << " m (check the units of <inertia>)";
          fail(sourceName, m.str(), elementLine(xml, "link", ul.name));
        }
      }
      // A zero-mass inertial is how URDF writes "this link is a massless frame".
      if (inertial.mass > 0.0) link.inertial = inertial;
    }
    for (const auto& uc : ul.collision_array) {
      if (!uc || !uc->geometry) continue;
      CollisionShape cs;
      cs.shape = toShape(*uc->geometry, ul.name, sourceName);
      cs.origin = toPose(uc->origin);
      if (!finitePose(cs.origin))
        fail(sourceName, "link '" + ul.name + "': collision origin has a non-finite number");
      link.collisions.push_back(cs);
    }
    model->links_.push_back(std::move(link));
  }
  // A link moved by a joint needs mass (its own, or that of links fixed to it): the engines
  // cannot integrate a massless moving body (ODE refuses it, Bullet moves it arbitrarily).
  std::vector<double> groupMass(model->links_.size(), 0.0);
  for (std::size_t i = model->links_.size(); i-- > 0;) {
    const Link& l = model->links_[i];
    groupMass[i] += l.inertial ? l.inertial->mass : 0.0;
    if (l.parentJoint < 0) continue;
    const Joint& j = model->joints_[static_cast<std::size_t>(l.parentJoint)];
    if (j.type == JointType::Fixed) {
      groupMass[static_cast<std::size_t>(j.parentLink)] += groupMass[i];
    } else if (!(groupMass[i] > 0.0)) {
      fail(sourceName,
           "link '" + l.name + "' is moved by joint '" + j.name +
               "' but has no mass (nor has any link fixed to it); give it an <inertial> with mass > 0",
           elementLine(xml, "link", l.name));
    } else if (groupMass[i] < kMinMovingLinkMass || groupMass[i] > kMaxMovingLinkMass) {
      // ODE aborted on a 1e-20 kg link (its quaternion could not be normalised) and blew up
      // at 1e12 kg against the gram-to-tonne objects.
      std::ostringstream m;
      m << "link '" << l.name << "' is moved by joint '" << j.name << "' and weighs " << groupMass[i]
        << " kg (with the links fixed to it); a moving link weighs " << kMinMovingLinkMass << " to "
        << kMaxMovingLinkMass << " kg";
      fail(sourceName, m.str(), elementLine(xml, "link", l.name));
    } else if (l.inertial) {
      const Eigen::SelfAdjointEigenSolver<Mat3> eig(l.inertial->inertia);
      // The largest moment: a thin rod's axial one may round to 0 (or just below) in an export.
      if (eig.eigenvalues().maxCoeff() < kMinMovingLinkInertia) {
        std::ostringstream m;
        m << "link '" << l.name << "' is moved by joint '" << j.name << "' but its largest principal moment of inertia is "
          << eig.eigenvalues().maxCoeff() << " kg m^2; a moving link needs at least " << kMinMovingLinkInertia
          << " kg m^2 (ODE cannot integrate a body without rotational inertia)";
        fail(sourceName, m.str(), elementLine(xml, "link", l.name));
      }
    }
  }
  return model;
}

int RobotModel::findLink(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotModel::findJoint(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

// The child frame of a joint at `value` (rad or m), in the parent link frame.
Pose jointTransform(const Joint& j, double value) {
  switch (j.type) {
    case JointType::Revolute:
    case JointType::Continuous:
      return j.origin * Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd(value, j.axis)));
    case JointType::Prismatic:
      return j.origin * Pose(j.axis * value, Quat::Identity());
    case JointType::Fixed:
      break;
  }
  return j.origin;
}

}  // namespace

std::vector<Pose> RobotModel::linkPoses(const Pose& base, const std::vector<double>& q,
                                        double fingerPosition) const {
  if (q.size() != armJoints_.size())
    throw Error("RobotModel::linkPoses: got " + std::to_string(q.size()) +
                " joint values, robot '" + name_ + "' has " + std::to_string(armJoints_.size()) +
                " arm joints");
  std::vector<Pose> poses(links_.size());
  poses[0] = base;
  std::size_t arm = 0;
  // links_[k] is the child of joints_[k - 1] and its parent precedes it.
  for (std::size_t k = 1; k < links_.size(); ++k) {
    const Joint& j = joints_[k - 1];
    double value = 0.0;
    if (j.type == JointType::Revolute || j.type == JointType::Continuous)
      value = q[arm++];
    else if (j.type == JointType::Prismatic)
      value = fingerPosition;
    poses[k] = poses[j.parentLink] * jointTransform(j, value);
  }
  return poses;
}

Pose RobotModel::linkPose(int link, const Pose& base, const std::vector<double>& q,
                          double fingerPosition) const {
  if (link < 0 || link >= static_cast<int>(links_.size()))
    throw Error("RobotModel::linkPose: link index " + std::to_string(link) + " out of range for '" +
                name_ + "' (" + std::to_string(links_.size()) + " links)");
  if (q.size() != armJoints_.size())
    throw Error("RobotModel::linkPose: got " + std::to_string(q.size()) + " joint values, robot '" +
                name_ + "' has " + std::to_string(armJoints_.size()) + " arm joints");
  // Walk up to the root, then compose downwards (root side first) in the same order as
  // linkPoses(), so both give bit-identical results.
  std::vector<int> chain;
  for (int l = link; links_[l].parentJoint >= 0; l = joints_[links_[l].parentJoint].parentLink)
    chain.push_back(links_[l].parentJoint);
  Pose pose = base;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const Joint& j = joints_[*it];
    double value = 0.0;
    if (j.type == JointType::Revolute || j.type == JointType::Continuous) {
      // armJoints_ is sorted (tree order), so the position in it is the control index.
      const auto pos = std::lower_bound(armJoints_.begin(), armJoints_.end(), *it);
      value = q[static_cast<std::size_t>(pos - armJoints_.begin())];
    } else if (j.type == JointType::Prismatic) {
      value = fingerPosition;
    }
    pose = pose * jointTransform(j, value);
  }
  return pose;
}

double RobotModel::fingerPositionForOpening(double opening) const {
  if (fingerJoints_.empty())
    throw Error("robot '" + name_ + "' (" + sourcePath_ + ") has no prismatic finger joints");
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  for (int j : fingerJoints_) {
    lower = std::max(lower, joints_[j].limits.lower);
    upper = std::min(upper, joints_[j].limits.upper);
  }
  // Each finger moves by its joint value from the closed position, so two fingers open by 2v.
  return std::clamp(opening / 2.0, lower, std::max(lower, upper));
}

}  // namespace kpmp
