// loadScene: YAML -> SceneDescription, reporting every problem with file, line and key.
//
// Schema (R = required, default in brackets; SI units; paths relative to the scene file):
//   name: R string
//   robot: R {urdf: R path, base_pose: R pose, end_effector [gripper_tcp],
//             initial_joints: R [rad, one per arm joint], gripper_opening [0.08 m],
//             friction [0.8]}
//   table: R {size: R [x, y, z] m, pose: R pose (level: yaw only), friction [0.5]}
//   objects: R list of {name: R, role: R target|manipulatable|fixed, class [inferred],
//             shape: R {type: box, size: [x, y, z]} | {type: cylinder|capsule, radius, length}
//                    | {type: sphere, radius},
//             pose: R pose, mass: R kg (1e-3..1e3) unless fixed, friction [0.5],
//             restitution [0] (bounce between two objects: ODE multiplies the pair's, Bullet
//             multiplies their square roots; the table and the robot's links have 0, so an object
//             does not bounce off them)}
//   uncertainty: {position_sigma [0 m], yaw_sigma [0 rad]}
//   gravity: [0, 0, -9.81]
//   pose = {xyz: R [x, y, z], rpy: [roll, pitch, yaw] rad, URDF convention}
// Unknown keys are errors (with the closest known key suggested), so a typo never silently
// falls back to a default.
#include <filesystem>

#include "core/scene.h"
#include "core/scene_validation.h"
#include "core/yaml_util.h"

namespace kpmp {

namespace {

using detail::indexKey;
using detail::MapReader;
using detail::Need;
using detail::Reader;

bool parseRole(MapReader& map, BodyRole& role) {
  std::string text;
  if (!map.string("role", text, Need::Required)) return false;
  if (text == "target")
    role = BodyRole::Target;
  else if (text == "manipulatable")
    role = BodyRole::Manipulatable;
  else if (text == "fixed")
    role = BodyRole::Fixed;
  else {
    const std::vector<std::string> roles{"target", "manipulatable", "fixed"};
    std::string message = "unknown role '" + text + "'";
    const std::string best = detail::closestMatch(text, roles);
    message += best.empty() ? "; expected target, manipulatable or fixed"
                            : "; did you mean '" + best + "'?";
    map.reader().error(map.keyLocation("role"), map.keyPath("role"), message);
    return false;
  }
  return true;
}

bool parseShape(MapReader& parent, Shape& shape) {
  const YAML::Node* node = parent.get("shape", Need::Required);
  if (!node) return false;
  const std::string key = parent.keyPath("shape");
  // The keys a shape may have depend on its type; read the type first to check the rest.
  std::string type;
  if (node->IsMap() && (*node)["type"] && (*node)["type"].IsScalar())
    type = (*node)["type"].Scalar();
  std::vector<std::string> known{"type"};
  if (type == "box")
    known.push_back("size");
  else if (type == "sphere")
    known.push_back("radius");
  else if (type == "cylinder" || type == "capsule")
    known.insert(known.end(), {"radius", "length"});
  else
    known.insert(known.end(), {"size", "radius", "length"});

  MapReader map(parent.reader(), *node, key, known);
  if (!map.ok()) return false;
  if (!map.string("type", type, Need::Required)) return false;
  bool good = true;
  if (type == "box") {
    shape.type = ShapeType::Box;
    good = map.vec3("size", shape.size, Need::Required);
  } else if (type == "cylinder" || type == "capsule") {
    shape.type = type == "cylinder" ? ShapeType::Cylinder : ShapeType::Capsule;
    good = map.number("radius", shape.radius, Need::Required);
    good = map.number("length", shape.length, Need::Required) && good;
  } else if (type == "sphere") {
    shape.type = ShapeType::Sphere;
    good = map.number("radius", shape.radius, Need::Required);
  } else {
    const std::vector<std::string> types{"box", "cylinder", "sphere", "capsule"};
    std::string message = "unknown shape type '" + type + "'";
    const std::string best = detail::closestMatch(type, types);
    message += best.empty() ? "; expected box, cylinder, sphere or capsule"
                            : "; did you mean '" + best + "'?";
    map.reader().error(map.keyLocation("type"), map.keyPath("type"), message);
    return false;
  }
  return good;
}

void parseObject(Reader& reader, const YAML::Node& node, std::size_t index,
                 ObjectDescription& object) {
  const std::string key = indexKey("objects", index);
  reader.remember(key, detail::toLocation(node.Mark()));
  object.sourceLine = detail::toLocation(node.Mark()).line;
  MapReader map(reader, node, key,
                {"name", "role", "class", "shape", "pose", "mass", "friction", "restitution"});
  if (!map.ok()) return;
  map.string("name", object.name, Need::Required);
  const bool roleKnown = parseRole(map, object.role);
  // Left out, the rules infer the class from the shape; given, it must name one.
  if (map.string("class", object.objectClass, Need::Optional) && object.objectClass.empty())
    reader.error(map.keyLocation("class"), key + ".class",
                 "is empty; name an ontology class or leave the key out to let the rules infer it");
  parseShape(map, object.shape);
  map.pose("pose", object.pose, Need::Required);
  // Fixed objects never move, so their mass is irrelevant and may be left out.
  const bool needsMass = roleKnown && object.role != BodyRole::Fixed;
  map.number("mass", object.mass, needsMass ? Need::Required : Need::Optional);
  map.number("friction", object.friction, Need::Optional);
  map.number("restitution", object.restitution, Need::Optional);
}

bool parseRobot(Reader& reader, MapReader& top, SceneDescription& scene) {
  const YAML::Node* node = top.get("robot", Need::Required);
  if (!node) return false;
  MapReader map(
      reader, *node, "robot",
      {"urdf", "base_pose", "end_effector", "initial_joints", "gripper_opening", "friction"});
  if (!map.ok()) return false;
  auto& robot = scene.robot;
  bool modelReported = false;
  if (map.existingFile("urdf", robot.urdfPath, Need::Required)) {
    try {
      scene.robotModel = RobotModel::loadUrdf(robot.urdfPath);
    } catch (const Error& e) {
      // Keep the URDF loader's own words, but point at the scene key that named the file.
      for (const auto& d : e.diagnostics())
        reader.error(map.keyLocation("urdf"), "robot.urdf",
                     "cannot load URDF '" + robot.urdfPath + "': " + d.format());
      modelReported = true;
    }
  } else {
    modelReported = true;
  }
  map.pose("base_pose", robot.basePose, Need::Required);
  map.string("end_effector", robot.endEffector, Need::Optional);
  map.numbers("initial_joints", robot.initialJoints, Need::Required);
  map.number("gripper_opening", robot.gripperOpening, Need::Optional);
  map.number("friction", robot.friction, Need::Optional);
  return modelReported;
}

}  // namespace

SceneHandle loadScene(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  Reader reader(path, absolute.parent_path().string());
  const YAML::Node doc = detail::loadDocument(reader, path);
  if (reader.hasErrors()) throw Error(reader.takeDiagnostics());

  auto scene = std::make_shared<SceneDescription>();
  scene->sourcePath = absolute.string();
  MapReader top(reader, doc, "", {"name", "robot", "table", "objects", "uncertainty", "gravity"});
  if (!top.ok()) throw Error(reader.takeDiagnostics());

  top.string("name", scene->name, Need::Required);
  const bool robotReported = parseRobot(reader, top, *scene);

  if (const YAML::Node* table = top.get("table", Need::Required)) {
    MapReader map(reader, *table, "table", {"size", "pose", "friction"});
    if (map.ok()) {
      map.vec3("size", scene->table.size, Need::Required);
      map.pose("pose", scene->table.pose, Need::Required);
      map.number("friction", scene->table.friction, Need::Optional);
    }
  }

  if (const YAML::Node* objects = top.get("objects", Need::Required)) {
    if (!objects->IsSequence()) {
      reader.error(top.keyLocation("objects"), "objects",
                   "expected a list of objects, got " + detail::describeNode(*objects));
    } else {
      scene->objects.resize(objects->size());
      for (std::size_t i = 0; i < objects->size(); ++i)
        parseObject(reader, (*objects)[i], i, scene->objects[i]);
    }
  }

  if (const YAML::Node* u = top.get("uncertainty", Need::Optional)) {
    MapReader map(reader, *u, "uncertainty", {"position_sigma", "yaw_sigma"});
    if (map.ok()) {
      map.number("position_sigma", scene->uncertainty.positionSigma, Need::Optional);
      map.number("yaw_sigma", scene->uncertainty.yawSigma, Need::Optional);
    }
  }
  top.vec3("gravity", scene->gravity, Need::Optional);

  detail::ValidationContext context;
  context.file = reader.file();
  context.locate = [&reader](const std::string& key) -> std::pair<int, int> {
    const auto at = reader.locate(key);
    return {at.line, at.column};
  };
  context.broken = [&reader](const std::string& key) { return reader.broken(key); };
  context.robotAlreadyReported = robotReported;
  for (auto& d : detail::validateScene(*scene, context)) reader.add(std::move(d));

  if (reader.hasErrors()) throw Error(reader.takeDiagnostics());
  return scene;
}

}  // namespace kpmp
