// The C++/Prolog bridge: K_m computed by the shipped rules over the shipped ontology, for inline
// scenes and for the shipped run files; rules and individuals read from files at run time; and
// every error a user can cause naming the file at fault.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <string>
#include <tuple>
#include <thread>

#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include "core/run_config.h"
#include "knowledge/reasoner.h"
#include "tests/support/scenes.h"

namespace fs = std::filesystem;
using namespace kpmp;

namespace {

const std::string kSource = KPMP_SOURCE_DIR;
const std::string kOntology = kSource + "/configs/knowledge/kpmp.owl";
const std::string kRules = kSource + "/configs/knowledge/reasoning.pl";

KnowledgeConfig shippedConfig() { return KnowledgeConfig{kOntology, kRules, ""}; }

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A per-test scratch directory under the build tree.
std::string scratchDir(const std::string& name) {
  const fs::path dir = fs::path(KPMP_BINARY_DIR) / "tests" / "knowledge_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = (fs::path(dir) / name).string();
  std::ofstream(path) << text;
  return path;
}

// The shipped rules with one piece of text replaced (the replaced text must exist).
std::string editedRules(const std::string& dir, const std::string& from, const std::string& to,
                        const std::string& name = "rules.pl") {
  std::string rules = readFile(kRules);
  const auto at = rules.find(from);
  REQUIRE(at != std::string::npos);
  rules.replace(at, from.size(), to);
  return writeFile(dir, name, rules);
}

/// The shipped rules with `clause` (ending in "!.") answering compute_target_region/2 first.
std::string targetRegionAnsweredBy(const std::string& dir, const std::string& clause) {
  const std::string head =
      "compute_target_region(Target, region(target_box_gripper_reach, box(X, Y, Z, HX, HY, HZ))) :-";
  return editedRules(dir, head, clause + "\n" + head);
}

ObjectDescription makeObject(const std::string& name, BodyRole role, const Shape& shape,
                             const Vec3& xy, double tableTop, double mass = 0.3) {
  ObjectDescription o;
  o.name = name;
  o.role = role;
  o.shape = shape;
  o.pose = Pose(Vec3(xy.x(), xy.y(), tableTop + shape.localHalfExtents().z()), Quat::Identity());
  o.mass = mass;
  return o;
}

// The blocked scene plus a tall bottle near the target and a box far from it.
std::shared_ptr<SceneDescription> clutteredScene() {
  auto scene = test::makeBlockedScene();
  const double top = scene->table.topHeight();
  scene->objects.push_back(makeObject("bottle", BodyRole::Manipulatable,
                                      Shape::cylinder(0.03, 0.20), Vec3(0.70, -0.12, 0), top));
  scene->objects.push_back(makeObject("far_box", BodyRole::Manipulatable,
                                      Shape::box(Vec3(0.08, 0.08, 0.06)), Vec3(0.35, -0.45, 0),
                                      top));
  return scene;
}

Box worldAabb(const ObjectDescription& o) {
  Box b;
  b.pose = Pose(o.pose.position, Quat::Identity());
  Box local;
  local.pose = o.pose;
  local.halfExtents = o.shape.localHalfExtents();
  b.halfExtents = local.aabbHalfExtents();
  return b;
}

// Highest point (object frame z) of a region box.
double regionTop(const ManipulationRegion& r) {
  return r.box.pose.position.z() + r.box.halfExtents.z();
}

// Runs reason() expecting an Error; returns its first diagnostic.
const std::string kExampleIndividuals = kSource + "/configs/knowledge/scenario1_individuals.owl";

/// The shipped example individuals file with each (from, to) replaced once, written to `dir`.
std::string editedIndividuals(const std::string& dir,
                              const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string owl = readFile(kExampleIndividuals);
  for (const auto& [from, to] : edits) {
    const auto at = owl.find(from);
    REQUIRE(at != std::string::npos);
    owl.replace(at, from.size(), to);
  }
  return writeFile(dir, "individuals.owl", owl);
}

/// 1-based line of the first `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

Diagnostic expectError(const SceneDescription& scene, const KnowledgeConfig& config,
                       const ReasonerOptions& options = {}) {
  try {
    reason(scene, config, options);
  } catch (const Error& e) {
    REQUIRE_FALSE(e.diagnostics().empty());
    INFO(e.diagnostics().front().format());
    return e.diagnostics().front();
  }
  FAIL("reason() did not throw");
  return {};
}

/// The first error of reasoning over scenario1 with the given individuals file.
Diagnostic individualsError(const std::string& individuals) {
  return expectError(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                     KnowledgeConfig{kOntology, kRules, individuals});
}

}  // namespace

TEST_CASE("gripper geometry is read from the shipped URDF's finger links", "[knowledge]") {
  auto robot = RobotModel::loadUrdf(test::robotUrdfPath());
  const GripperGeometry g = gripperGeometry(*robot);
  CHECK(g.fingerLength == Approx(0.075));
  CHECK(g.fingerWidth == Approx(0.020));
  CHECK(g.fingerThickness == Approx(0.016));
  CHECK(g.maxAperture == Approx(0.11).margin(1e-6));
}

TEST_CASE("the target region is centred on the target and contains it", "[knowledge]") {
  auto scene = clutteredScene();
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  const ObjectDescription& target = scene->objects[scene->targetIndex()];

  CHECK(km.targetRegionRule == "target_box_gripper_reach");
  CHECK((km.targetRegion.pose.position - target.pose.position).norm() < 1e-9);
  // Every corner of the target's bounding box lies inside the region.
  const Box aabb = worldAabb(target);
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner = aabb.pose.position + Vec3((i & 1 ? 1 : -1) * aabb.halfExtents.x(),
                                                  (i & 2 ? 1 : -1) * aabb.halfExtents.y(),
                                                  (i & 4 ? 1 : -1) * aabb.halfExtents.z());
    CHECK(km.targetRegion.contains(corner));
  }
  // Sides from the gripper: its opening plus the finger length (0.075 m) beyond the target's
  // radius (0.025 m) horizontally, one finger length beyond its half height vertically.
  const double opening = scene->robot.gripperOpening;
  CHECK(km.targetRegion.halfExtents.x() == Approx(0.025 + opening + 0.075));
  CHECK(km.targetRegion.halfExtents.y() == Approx(0.025 + opening + 0.075));
  CHECK(km.targetRegion.halfExtents.z() == Approx(0.075 + 0.075));

  // A wider opening gives a wider region.
  scene->robot.gripperOpening = opening + 0.02;
  const ManipulationKnowledge wider = reason(*scene, shippedConfig());
  CHECK(wider.targetRegion.halfExtents.x() == Approx(km.targetRegion.halfExtents.x() + 0.02));
  CHECK(km.inTargetRegion("target"));
}

TEST_CASE("objects in the target region: near manipulatable ones, never far or fixed ones",
          "[knowledge]") {
  auto scene = clutteredScene();
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  CHECK(km.inTargetRegion("blocker"));
  CHECK(km.inTargetRegion("bottle"));
  CHECK_FALSE(km.inTargetRegion("far_box"));
  CHECK_FALSE(km.inTargetRegion("wall"));  // overlaps the region but is fixed
  // Reported in scene order.
  CHECK(km.objectsInTargetRegion == std::vector<std::string>{"target", "blocker", "bottle"});
  // The answer agrees with a geometric overlap test on the C++ side.
  for (const auto& o : scene->objects) {
    if (o.role == BodyRole::Fixed) continue;
    CHECK(km.inTargetRegion(o.name) == km.targetRegion.overlaps(worldAabb(o)));
  }
}

TEST_CASE("every scene object is classified and gets regions by its class", "[knowledge]") {
  auto scene = clutteredScene();
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  REQUIRE(km.objects.size() == scene->objects.size());
  for (std::size_t i = 0; i < km.objects.size(); ++i)
    CHECK(km.objects[i].name == scene->objects[i].name);

  SECTION("fixed objects and the target have no regions") {
    CHECK(km.find("wall")->regions.empty());
    CHECK(km.find("target")->regions.empty());
    CHECK(km.find("target")->objectClass == "TallThinObject");
  }
  SECTION("a tall thin object's regions lie below its centre of mass, on its sides") {
    const ObjectKnowledge* bottle = km.find("bottle");
    REQUIRE(bottle);
    CHECK(bottle->objectClass == "TallThinObject");
    REQUIRE_FALSE(bottle->regions.empty());
    const ObjectDescription& o = scene->objects[scene->findObject("bottle")];
    for (const auto& r : bottle->regions) {
      CHECK(r.rule == "tall_thin_below_com");
      CHECK(regionTop(r) <= 1e-12);
      // In the world: below the COM height.
      CHECK((o.pose * r.box.pose).position.z() + r.box.halfExtents.z() <=
            o.pose.position.z() + 1e-12);
      // A point on the side surface just below the COM is inside; the top centre is not.
      CHECK(r.box.contains(Vec3(0.03, 0.0, -0.02)));
      CHECK_FALSE(r.box.contains(Vec3(0.0, 0.0, 0.10)));
    }
  }
  SECTION("a low wide box gets one region per side face, never on top") {
    const ObjectKnowledge* blocker = km.find("blocker");
    REQUIRE(blocker);
    CHECK(blocker->objectClass == "LowWideBox");
    REQUIRE(blocker->regions.size() == 4);
    const Vec3 h(0.03, 0.06, 0.05);
    const Vec3 faceCentres[] = {Vec3(h.x(), 0, 0), Vec3(-h.x(), 0, 0), Vec3(0, h.y(), 0),
                                Vec3(0, -h.y(), 0)};
    for (const Vec3& c : faceCentres) {
      const auto hits =
          std::count_if(blocker->regions.begin(), blocker->regions.end(),
                        [&](const ManipulationRegion& r) { return r.box.contains(c); });
      CHECK(hits == 1);
    }
    for (const auto& r : blocker->regions) {
      CHECK(r.rule == "low_wide_box_side_faces");
      CHECK(regionTop(r) < h.z());  // never on top
      CHECK_FALSE(r.box.contains(Vec3(0, 0, h.z())));
    }
  }
}

TEST_CASE("a class asserted in the scene wins over the inferred one", "[knowledge]") {
  auto scene = clutteredScene();
  // A low box declared tall-thin (e.g. a fragile stack): handled as tall-thin.
  scene->objects[scene->findObject("blocker")].objectClass = "TallThinObject";
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  const ObjectKnowledge* blocker = km.find("blocker");
  CHECK(blocker->objectClass == "TallThinObject");
  for (const auto& r : blocker->regions) {
    CHECK(r.rule == "tall_thin_below_com");
    CHECK(regionTop(r) <= 1e-12);
  }
}

TEST_CASE("a user subclass added to the ontology is handled like its superclass", "[knowledge]") {
  const std::string dir = scratchDir("subclass");
  std::string owl = readFile(kOntology);
  const std::string anchor = "<!-- regions -->";
  const auto at = owl.find(anchor);
  REQUIRE(at != std::string::npos);
  owl.insert(at,
             "<owl:Class rdf:about=\"#Bottle\"><rdfs:subClassOf rdf:resource=\"#TallThinObject\"/>"
             "</owl:Class>\n");
  const std::string ontology = writeFile(dir, "kpmp_bottle.owl", owl);
  auto scene = clutteredScene();
  scene->objects[scene->findObject("bottle")].objectClass = "Bottle";
  const ManipulationKnowledge km = reason(*scene, KnowledgeConfig{ontology, kRules, ""});
  const ObjectKnowledge* bottle = km.find("bottle");
  CHECK(bottle->objectClass == "Bottle");
  REQUIRE_FALSE(bottle->regions.empty());
  CHECK(bottle->regions.front().rule == "tall_thin_below_com");
}

TEST_CASE("a scene class the ontology makes contradictory is refused: two disjoint classes or another role",
          "[knowledge][errors]") {
  // The individuals path refused an individual whose role classes contradict the scene; a class
  // named in the scene file (objects[i].class) passed with the same contradiction, and the rules
  // computed regions from whichever class they met first, or a second target.
  const std::string dir = scratchDir("contradictory_class");
  const std::string anchor = "<!-- regions -->";
  for (const auto& [supers, expected] : std::vector<std::pair<std::string, std::string>>{
           {"#TallThinObject\"/><rdfs:subClassOf rdf:resource=\"#LowWideBox", "classes the ontology declares disjoint"},
           {"#TallThinObject\"/><rdfs:subClassOf rdf:resource=\"#FixedObject", "classes the ontology declares disjoint"},
           {"#TallThinObject\"/><rdfs:subClassOf rdf:resource=\"#TargetObject",
            "its class makes it a kpmp:TargetObject, but the scene makes it a ManipulatableObject"}}) {
    INFO(supers);
    std::string owl = readFile(kOntology);
    const auto at = owl.find(anchor);
    REQUIRE(at != std::string::npos);
    owl.insert(at, "<owl:Class rdf:about=\"#Bottle\"><rdfs:subClassOf rdf:resource=\"" + supers +
                       "\"/></owl:Class>\n");
    const std::string ontology = writeFile(dir, "kpmp_bottle.owl", owl);
    auto scene = clutteredScene();
    scene->objects[scene->findObject("bottle")].objectClass = "Bottle";
    const Diagnostic d = expectError(*scene, KnowledgeConfig{ontology, kRules, ""});
    CHECK_THAT(d.message, Catch::Contains("object 'bottle'") && Catch::Contains(expected));
  }
}

TEST_CASE("a cycle in the ontology's class hierarchy is refused at a statement on it", "[knowledge][errors]") {
  const std::string dir = scratchDir("cycle");
  std::string owl = readFile(kOntology);
  const std::string anchor = "<!-- regions -->";
  const auto at = owl.find(anchor);
  REQUIRE(at != std::string::npos);
  // PhysicalEntity under TallThinObject: every class would then be every other, roles included.
  owl.insert(at,
             "<owl:Class rdf:about=\"#PhysicalEntity\"><rdfs:subClassOf rdf:resource=\"#TallThinObject\"/>"
             "</owl:Class>\n");
  const std::string ontology = writeFile(dir, "kpmp_cycle.owl", owl);
  auto scene = clutteredScene();
  const Diagnostic d = expectError(*scene, KnowledgeConfig{ontology, kRules, ""});
  CHECK(d.file == ontology);
  CHECK(d.key == "knowledge.ontology");
  CHECK(d.line > 0);
  CHECK_THAT(d.message, Catch::Contains("cycle"));
}

TEST_CASE("a changed rules file changes the result without recompiling", "[knowledge]") {
  const std::string dir = scratchDir("changed_rules");
  auto scene = clutteredScene();
  const ManipulationKnowledge before = reason(*scene, shippedConfig());
  REQUIRE(before.find("bottle")->objectClass == "TallThinObject");

  // A stricter tall-thin threshold: the bottle (h/w = 3.3) becomes a compact object, and a
  // renamed target-region rule shows up in the answer.
  std::string rules = readFile(kRules);
  for (auto [from, to] :
       {std::pair<std::string, std::string>{"tall_thin_ratio(1.5).", "tall_thin_ratio(5.0)."},
        {"region(target_box_gripper_reach,", "region(my_target_rule,"}}) {
    const auto at = rules.find(from);
    REQUIRE(at != std::string::npos);
    rules.replace(at, from.size(), to);
  }
  const std::string edited = writeFile(dir, "rules.pl", rules);
  const ManipulationKnowledge after = reason(*scene, KnowledgeConfig{kOntology, edited, ""});
  CHECK(after.targetRegionRule == "my_target_rule");
  CHECK(after.find("bottle")->objectClass == "CompactObject");
  CHECK(after.find("bottle")->regions.front().rule == "compact_sides_below_top");

  // Editing the same file again in place is seen too (no caching by path).
  std::ofstream(edited) << readFile(kRules);
  const ManipulationKnowledge again = reason(*scene, KnowledgeConfig{kOntology, edited, ""});
  CHECK(again.targetRegionRule == "target_box_gripper_reach");
  CHECK(again.find("bottle")->objectClass == "TallThinObject");
}

TEST_CASE("individuals can come from a user's OWL file", "[knowledge]") {
  const std::string dir = scratchDir("individuals");
  auto scene = clutteredScene();
  // What another tool might export: the objects only (the robot comes from the scene), named by
  // kpmp:hasName, with the bottle's class asserted and a manipulation constraint on the blocker.
  std::ostringstream owl;
  owl.precision(17);
  owl << "<?xml version=\"1.0\"?>\n"
         "<rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\"\n"
         "         xmlns:kpmp=\"http://kpmp.org/ontology/kpmp.owl#\">\n";
  for (const auto& o : scene->objects) {
    const char* role = o.role == BodyRole::Target  ? "TargetObject"
                       : o.role == BodyRole::Fixed ? "FixedObject"
                                                   : "ManipulatableObject";
    owl << "<kpmp:" << role << " rdf:about=\"http://example.org/lab#obj_" << o.name << "\">\n"
        << "  <kpmp:hasName>" << o.name << "</kpmp:hasName>\n"
        << "  <kpmp:hasPositionX>" << o.pose.position.x() << "</kpmp:hasPositionX>\n"
        << "  <kpmp:hasPositionY>" << o.pose.position.y() << "</kpmp:hasPositionY>\n"
        << "  <kpmp:hasPositionZ>" << o.pose.position.z() << "</kpmp:hasPositionZ>\n";
    if (o.shape.type == ShapeType::Box)
      owl << "  <kpmp:hasShapeType>box</kpmp:hasShapeType>\n"
          << "  <kpmp:hasSizeX>" << o.shape.size.x() << "</kpmp:hasSizeX>\n"
          << "  <kpmp:hasSizeY>" << o.shape.size.y() << "</kpmp:hasSizeY>\n"
          << "  <kpmp:hasSizeZ>" << o.shape.size.z() << "</kpmp:hasSizeZ>\n";
    else
      owl << "  <kpmp:hasShapeType>cylinder</kpmp:hasShapeType>\n"
          << "  <kpmp:hasRadius>" << o.shape.radius << "</kpmp:hasRadius>\n"
          << "  <kpmp:hasLength>" << o.shape.length << "</kpmp:hasLength>\n";
    if (o.name == "blocker")
      owl << "  <kpmp:hasManipulationRegion><kpmp:ManipulationRegion>"
             "<kpmp:hasCentreX>-0.03</kpmp:hasCentreX><kpmp:hasCentreY>0</kpmp:hasCentreY>"
             "<kpmp:hasCentreZ>-0.02</kpmp:hasCentreZ><kpmp:hasHalfExtentX>0.01</"
             "kpmp:hasHalfExtentX>"
             "<kpmp:hasHalfExtentY>0.05</kpmp:hasHalfExtentY><kpmp:hasHalfExtentZ>0.02</"
             "kpmp:hasHalfExtentZ>"
             "</kpmp:ManipulationRegion></kpmp:hasManipulationRegion>\n";
    owl << "</kpmp:" << role << ">\n";
  }
  const std::string body = owl.str();
  const std::string full = body + "</rdf:RDF>\n";
  const std::string individuals = writeFile(dir, "lab.owl", full);

  SECTION("the file's knowledge is used as it is") {
    const ManipulationKnowledge fromFile =
        reason(*scene, KnowledgeConfig{kOntology, kRules, individuals});
    const ManipulationKnowledge fromScene = reason(*scene, shippedConfig());
    CHECK(fromFile.objectsInTargetRegion == fromScene.objectsInTargetRegion);
    CHECK(fromFile.targetRegion.halfExtents.isApprox(fromScene.targetRegion.halfExtents));
    CHECK(fromFile.find("bottle")->objectClass == "TallThinObject");
    // The asserted manipulation constraint replaces the computed side-face regions.
    const ObjectKnowledge* blocker = fromFile.find("blocker");
    REQUIRE(blocker->regions.size() == 1);
    CHECK(blocker->regions.front().rule == "asserted_manipulation_constraint");
    CHECK(blocker->regions.front().box.pose.position.isApprox(Vec3(-0.03, 0.0, -0.02)));
  }
  SECTION("a scene object missing from the file is an error naming the file") {
    auto more = clutteredScene();
    more->objects.push_back(makeObject("stranger", BodyRole::Manipulatable,
                                       Shape::box(Vec3(0.05, 0.05, 0.05)), Vec3(0.5, 0.4, 0),
                                       more->table.topHeight()));
    const Diagnostic d = expectError(*more, KnowledgeConfig{kOntology, kRules, individuals});
    CHECK(d.file == individuals);
    CHECK_THAT(d.message, Catch::Contains("stranger"));
  }
  SECTION("an individual of a class unknown to the ontology is an error naming the file") {
    std::string bad = full;
    const std::string from =
        "<kpmp:ManipulatableObject rdf:about=\"http://example.org/lab#obj_bottle\">";
    const auto at = bad.find(from);
    REQUIRE(at != std::string::npos);
    bad.insert(at + from.size(),
               "<rdf:type rdf:resource=\"http://kpmp.org/ontology/kpmp.owl#Vase\"/>");
    const std::string path = writeFile(dir, "lab_vase.owl", bad);
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, kRules, path});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("Vase"));
  }
}

TEST_CASE("errors name the file at fault", "[knowledge][errors]") {
  const std::string dir = scratchDir("errors");
  auto scene = clutteredScene();
  // The error of rules whose compute_target_region/2 answers with `clause` first; it names them.
  auto refusedTargetRegion = [&](const std::string& clause) {
    const std::string path = targetRegionAnsweredBy(dir, clause);
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    return d;
  };
  // The error of rules whose gripper/1 call in the shipped rules is followed by `goal`, under a
  // 0.3 s rule time limit; it names them.
  auto refusedAfterGripper = [&](const std::string& goal) {
    const std::string path = editedRules(dir, "    gripper(G),\n", "    gripper(G), " + goal + ",\n");
    ReasonerOptions options;
    options.ruleTimeLimit = 0.3;
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""}, options);
    CHECK(d.file == path);
    return d;
  };

  SECTION("malformed OWL: file and the XML parser's line") {
    const std::string owl = readFile(kOntology);
    const std::string path = writeFile(dir, "truncated.owl", owl.substr(0, owl.size() / 2));
    const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.ontology");
    CHECK(d.line > 0);
  }
  SECTION("an empty ontology or rules file is named as empty") {
    const std::string path = writeFile(dir, "empty.owl", "");
    Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("empty"));
    const std::string rules = writeFile(dir, "empty.pl", "");
    d = expectError(*scene, KnowledgeConfig{kOntology, rules, ""});
    CHECK(d.file == rules);
    CHECK_THAT(d.message, Catch::Contains("empty"));
  }
  SECTION("an entity-expansion bomb in the ontology is refused at its declaration, before parsing") {
    // Nine levels of ten references: 3e10 characters, which SWI-Prolog's parser would allocate.
    std::string owl = readFile(kOntology);
    std::string bomb = "<!ENTITY l0 \"lollollollollollollollollollol\">";
    for (int i = 1; i <= 8; ++i) {
      bomb += "\n  <!ENTITY l" + std::to_string(i) + " \"";
      for (int k = 0; k < 10; ++k) bomb += "&l" + std::to_string(i - 1) + ";";
      bomb += "\">";
    }
    const std::string first = "<!ENTITY owl";
    const auto at = owl.find(first);
    REQUIRE(at != std::string::npos);
    owl.insert(at, bomb + "\n  ");
    const auto label = owl.find("<rdfs:label");
    REQUIRE(label != std::string::npos);
    owl.insert(label, "<!-- &l8; is never used: the declaration alone is refused -->\n");
    const std::string path = writeFile(dir, "bomb.owl", owl);
    const auto line = 1 + std::count(owl.begin(), owl.begin() + static_cast<std::ptrdiff_t>(owl.find("<!ENTITY l5")), '\n');
    const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.ontology");
    CHECK(d.line == line);
    CHECK_THAT(d.message, Catch::Contains("'l5' expands to more than"));
  }
  SECTION("a second document type declaration is refused at its line: its entities went unchecked") {
    std::string owl = readFile(kOntology);
    const auto root = owl.find("<rdf:RDF");
    REQUIRE(root != std::string::npos);
    owl.insert(root, "<!DOCTYPE rdf:RDF [ <!ENTITY a \"aaaa\"> ]>\n");
    const std::string path = writeFile(dir, "two_doctypes.owl", owl);
    const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.ontology");
    CHECK(d.line == 1 + std::count(owl.begin(), owl.begin() + static_cast<std::ptrdiff_t>(root), '\n'));
    CHECK_THAT(d.message, Catch::Contains("a second <!DOCTYPE>"));
  }
  SECTION("entity uses that add up past the document limit are refused at the use") {
    // One 512 KB entity used 40 times: each declaration is within the limit, the uses are not
    // (the parser would have built 20 MB of text, and 3000 uses of a 1 MB entity took minutes).
    std::string owl = readFile(kOntology);
    const std::string first = "<!ENTITY owl";
    const auto at = owl.find(first);
    REQUIRE(at != std::string::npos);
    owl.insert(at, "<!ENTITY big \"" + std::string(512 * 1024, 'x') + "\">\n  ");
    const auto label = owl.find("<rdfs:label");
    REQUIRE(label != std::string::npos);
    std::string uses;
    for (int i = 0; i < 40; ++i) uses += "<!-- -->\n<rdfs:comment>&big;</rdfs:comment>\n";
    owl.insert(label, uses);
    const std::string path = writeFile(dir, "many_uses.owl", owl);
    const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.ontology");
    CHECK(d.line > 1 + std::count(owl.begin(), owl.begin() + static_cast<std::ptrdiff_t>(label), '\n'));
    CHECK_THAT(d.message, Catch::Contains("'big' last") && Catch::Contains("expand to more than"));
  }
  SECTION("a 300 KB attribute or literal is read without overflowing the stack") {
    // The prescan's std::regex recursed once per character: SIGSEGV at about 100 KB.
    std::string owl = readFile(kOntology);
    const auto label = owl.find("<rdfs:label");
    REQUIRE(label != std::string::npos);
    owl.insert(label, "<rdfs:comment rdf:datatype=\"http://www.w3.org/2001/XMLSchema#string" + std::string(300000, 'x') +
                          "\">" + std::string(300000, ' ') + "</rdfs:comment>\n");
    const std::string path = writeFile(dir, "long_attribute.owl", owl);
    CHECK_NOTHROW(reason(*scene, KnowledgeConfig{path, kRules, ""}));
  }
  SECTION("an external entity, general or parameter, is refused at its declaration") {
    // A parameter entity was read as part of the DTD: /dev/zero grew kpmp by 512 MB, a FIFO
    // blocked it, and the error named the rules file.
    for (const std::string declaration : {"<!ENTITY % p SYSTEM \"/dev/zero\">", "<!ENTITY z SYSTEM \"/etc/hostname\">",
                                          "<!ENTITY q PUBLIC \"-//x//y\" \"/etc/hostname\">"}) {
      std::string owl = readFile(kOntology);
      const auto at = owl.find("<!ENTITY owl");
      REQUIRE(at != std::string::npos);
      owl.insert(at, declaration + "\n  ");
      const std::string path = writeFile(dir, "external.owl", owl);
      const auto line = 1 + std::count(owl.begin(), owl.begin() + static_cast<std::ptrdiff_t>(at), '\n');
      const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
      INFO(declaration);
      CHECK(d.file == path);
      CHECK(d.key == "knowledge.ontology");
      CHECK(d.line == line);
      CHECK_THAT(d.message, Catch::Contains("is external"));
    }
  }
  SECTION("a file that is not RDF at all") {
    const std::string path = writeFile(dir, "plain.owl", "this is not an ontology\n");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{path, kRules, ""});
    CHECK(d.file == path);
  }
  SECTION("missing ontology file") {
    const Diagnostic d = expectError(*scene, KnowledgeConfig{dir + "/nope.owl", kRules, ""});
    CHECK(d.file == dir + "/nope.owl");
    CHECK_THAT(d.message, Catch::Contains("not found"));
  }
  SECTION("syntax error in the rules: file, Prolog's line and message") {
    const std::string path = editedRules(dir, "tall_thin_ratio(1.5).", "tall_thin_ratio(1.5.");
    const std::string text = readFile(path);
    const auto line =
        1 + std::count(text.begin(), text.begin() + text.find("tall_thin_ratio(1.5."), '\n');
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.rules");
    CHECK(d.line == line);
    CHECK_THAT(d.message, Catch::Contains("Syntax error"));
  }
  SECTION("a predicate missing from the rules file is named") {
    std::string text = readFile(kRules);
    const std::string head = "\ncompute_manipulation_regions(";
    for (std::size_t at; (at = text.find(head)) != std::string::npos;)
      text.replace(at, head.size(), "\nrenamed_regions(");
    const std::string path = writeFile(dir, "rules.pl", text);
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("compute_manipulation_regions/2"));
  }
  SECTION("a rule that fails") {
    const std::string path = editedRules(dir, "    gripper(G),\n", "    gripper(G), fail,\n");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("compute_target_region") && Catch::Contains("failed"));
  }
  SECTION("a rule that throws") {
    const std::string path = editedRules(dir, "    gripper(G),\n", "    gripper(G), _ is 1 / 0,\n");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("raised") && Catch::Contains("zero_divisor"));
  }
  SECTION("a rule that never ends is stopped by the time limit") {
    const Diagnostic d = refusedAfterGripper("repeat, fail");
    CHECK_THAT(d.message, Catch::Contains("did not finish"));
  }
  SECTION("a rule time limit that is not a finite positive number is refused before reasoning") {
    // An infinite limit overflowed the watchdog's deadline (a library caller's value; the CLI
    // caps --rule-time-limit at 3600 s).
    for (const double limit : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::quiet_NaN()}) {
      ReasonerOptions options;
      options.ruleTimeLimit = limit;
      options.exitOnOverrun = true;
      CHECK_THROWS_WITH(reason(*scene, KnowledgeConfig{kOntology, kRules, ""}, options),
                        Catch::Contains("ruleTimeLimit must be a finite number of seconds > 0"));
    }
  }
  SECTION("a rules file that redefines a predicate of kpmp's bridge is refused") {
    // `kpmp_bridge:fail_with(_, _, _, _).` made every check of the rules' answers succeed: an
    // objects_in_target_region answer of [nosuch, 42] passed.
    const std::string path = editedRules(dir, "tall_thin_ratio(1.5).",
                                         "tall_thin_ratio(1.5).\nkpmp_bridge:fail_with(_, _, _, _).");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.rules");
    const std::string text = readFile(path);
    CHECK(d.line == 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find("kpmp_bridge:fail_with")), '\n'));
    CHECK_THAT(d.message, Catch::Contains("No permission to modify static procedure `kpmp_bridge:fail_with/4'"));
    // Refused as it was read: the bridge is intact for the next reasoning.
    CHECK_NOTHROW(reason(*scene, KnowledgeConfig{kOntology, kRules, ""}));
  }
  SECTION("an initialization directive in the rules is refused, not silently never run") {
    const std::string path =
        editedRules(dir, "tall_thin_ratio(1.5).", "tall_thin_ratio(1.5).\n:- initialization(format(user_error, \"x\", [])).");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    const std::string text = readFile(path);
    CHECK(d.line == 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find(":- initialization")), '\n'));
    CHECK_THAT(d.message, Catch::Contains("initialization/1") && Catch::Contains(":- Goal."));
  }
  SECTION("a thread the rules start is stopped when the reasoning ends") {
    // A detached thread that kept asserting facts grew kpmp to 2.8 GB while it planned. This one
    // appends to a file every 10 ms, so whether it still runs can be seen from outside.
    const std::string ticks = dir + "/ticks.txt";
    std::ofstream(ticks) << "";
    const std::string path = editedRules(
        dir, "tall_thin_ratio(1.5).",
        "tall_thin_ratio(1.5).\n:- thread_create(tick, _, [detached(true)]).\n"
        "tick :- repeat, setup_call_cleanup(open('" + ticks + "', append, S), write(S, x), close(S)), sleep(0.01), fail.");
    CHECK_NOTHROW(reason(*scene, KnowledgeConfig{kOntology, path, ""}));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto before = std::filesystem::file_size(ticks);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    CHECK(std::filesystem::file_size(ticks) == before);
  }
  SECTION("a rule computing a gigantic integer is stopped by the stack limit at once") {
    // GMP cannot be interrupted: 7**(10**9) ran 17 s past the rule time limit, in 1.2 GB.
    const std::string path = editedRules(dir, "    gripper(G),\n", "    gripper(G), _ is 7**(10**9),\n");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("raised") && Catch::Contains("Stack limit"));
  }
  SECTION("a rule's 300000-deep term is reported shortened, returned or thrown") {
    // SWI-Prolog writes terms by C recursion: such a term overflowed the C stack (exit 139).
    const std::string deep = "length(L, 300000), foldl([_, A, f(A)]>>true, L, x, T)";
    const std::string returned =
        targetRegionAnsweredBy(dir, "compute_target_region(_, region(T, box(0.7, 0, 0.5, 0.1, 0.1, 0.1))) :- " + deep + ", !.");
    Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, returned, ""});
    CHECK(d.file == returned);
    CHECK_THAT(d.message, Catch::Contains("f(f(f(") && Catch::Contains("..."));
    CHECK(d.message.size() < 1000);
    const std::string thrown = editedRules(dir, "    gripper(G),\n", "    gripper(G), " + deep + ", atom_length(T, _),\n");
    d = expectError(*scene, KnowledgeConfig{kOntology, thrown, ""});
    CHECK(d.file == thrown);
    CHECK_THAT(d.message, Catch::Contains("raised"));
    CHECK(d.message.size() < 1000);
    // A rule that writes such a term itself: knowledge_cli_deep_term_printed_by_the_rules_ends_with_exit_2.
  }
  SECTION("a rule that reads from the terminal gets end of file, not a hang") {
    const std::string path =
        editedRules(dir, "    gripper(G),\n", "    gripper(G), read(T), T == end_of_file,\n");
    CHECK_NOTHROW(reason(*scene, KnowledgeConfig{kOntology, path, ""}));
  }
  SECTION("a target region that does not contain the target is refused") {
    // It was accepted: the target then had no uncertainty and the planner found no goal, silently.
    const Diagnostic d =
        refusedTargetRegion("compute_target_region(_, region(r, box(900, 900, 900, 0.1, 0.1, 0.1))) :- !.");
    CHECK_THAT(d.message, Catch::Contains("does not contain the target's centre"));
  }
  SECTION("a rule that catches the time-out and answers late is refused") {
    // It answered after the limit and kpmp went on with exit 0.
    const Diagnostic d = refusedAfterGripper("catch((repeat, fail), _, true)");
    CHECK_THAT(d.message, Catch::Contains("did not finish within") && Catch::Contains("went on after the time-out"));
  }
  SECTION("a rule recursing without end is reported in one line naming the recursing goal") {
    // Prolog's own message is six lines of backtrace.
    const Diagnostic d = refusedTargetRegion(
        ":- set_prolog_flag(stack_limit, 20000000).\n"
        "deeper(N) :- M is N + 1, deeper(M), deeper_done(M).\ndeeper_done(_).\n"
        "compute_target_region(_, _) :- deeper(0), !.");
    CHECK_THAT(d.message, Catch::Contains("Stack limit") && Catch::Contains("non-terminating recursion in deeper("));
    CHECK(d.message.find('\n') == std::string::npos);
  }
  SECTION("a rule name with a control character is refused") {
    // It was printed raw: an escape sequence in a rules file reached the user's terminal.
    const Diagnostic d =
        refusedTargetRegion("compute_target_region(_, region('clear\\e[2Jscreen', box(0.6, 0, 0.5, 0.5, 0.5, 0.5))) :- !.");
    CHECK_THAT(d.message, Catch::Contains("printable"));
    CHECK(d.message.find('\x1b') == std::string::npos);
  }
  SECTION("a rule returning a malformed region") {
    const Diagnostic d = refusedTargetRegion("compute_target_region(_, nonsense) :- !.");
    CHECK_THAT(d.message, Catch::Contains("nonsense"));
  }
  SECTION("an object class unknown to the ontology names the scene and the class") {
    scene->sourcePath = "/somewhere/scene.yaml";
    scene->objects[scene->findObject("bottle")].objectClass = "Vase";
    scene->objects[scene->findObject("bottle")].sourceLine = 17;
    const Diagnostic d = expectError(*scene, shippedConfig());
    CHECK(d.file == "/somewhere/scene.yaml");
    CHECK(d.line == 17);
    CHECK(d.key == "objects[" + std::to_string(scene->findObject("bottle")) + "].class");
    CHECK_THAT(d.message, Catch::Contains("Vase") && Catch::Contains("bottle"));
  }
  SECTION("a class of the ontology that is not a shape class") {
    scene->objects[scene->findObject("bottle")].objectClass = "Robot";
    const Diagnostic d = expectError(*scene, shippedConfig());
    CHECK_THAT(d.message, Catch::Contains("ShapedObject"));
  }
  SECTION("a role class given as a pushable object's class") {
    // It passed: the object became a TargetObject or FixedObject and got no regions.
    scene->sourcePath = "/somewhere/scene.yaml";
    scene->objects[scene->findObject("bottle")].sourceLine = 17;
    for (const char* role : {"TargetObject", "FixedObject", "ManipulatableObject"}) {
      scene->objects[scene->findObject("bottle")].objectClass = role;
      const Diagnostic d = expectError(*scene, shippedConfig());
      CHECK(d.file == "/somewhere/scene.yaml");
      CHECK(d.line == 17);
      CHECK(d.key == "objects[" + std::to_string(scene->findObject("bottle")) + "].class");
      CHECK_THAT(d.message, Catch::Contains("bottle") && Catch::Contains(std::string("class ") + role + " is a role"));
    }
  }
  SECTION("halt in a rule or a directive is an error, not the end of kpmp") {
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"    gripper(G),\n", "    gripper(G), halt(0),\n"},
          {"tall_thin_ratio(1.5).", "tall_thin_ratio(1.5).\n:- halt."}}) {
      const std::string path = editedRules(dir, from, to);
      const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
      CHECK(d.file == path);
      CHECK_THAT(d.message, Catch::Contains("halt"));
    }
  }
  SECTION("halt from a thread the rules started is an error too") {
    // The guard was a per-thread global variable: a helper thread's halt ended kpmp with status 0.
    const std::string path = editedRules(dir, "tall_thin_ratio(1.5).",
                                         "tall_thin_ratio(1.5).\n:- thread_create(halt(0), _, [detached(true)]), sleep(0.5).");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("halt"));
  }
  SECTION("thread_exit or thread_signal in a rule or a directive is an error, not a crash") {
    // thread_exit/1 on kpmp's own thread ended the engine under the running query: SIGSEGV.
    for (const auto& [from, to, called] :
         {std::tuple<std::string, std::string, std::string>{"    gripper(G),\n", "    gripper(G), thread_exit(done),\n",
                                                            "thread_exit/1"},
          {"tall_thin_ratio(1.5).", "tall_thin_ratio(1.5).\n:- thread_exit(done).", "thread_exit/1"},
          {"tall_thin_ratio(1.5).", "tall_thin_ratio(1.5).\n:- catch(thread_signal(main, thread_exit(x)), _, true).",
           "thread_signal/2"}}) {
      const std::string path = editedRules(dir, from, to);
      const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
      CHECK(d.file == path);
      CHECK_THAT(d.message, Catch::Contains("the rules called " + called));
    }
    // The rules' module is fresh each call: the next reasoning with the shipped rules works.
    CHECK_NOTHROW(reason(*scene, shippedConfig()));
  }
  SECTION("a directive that never ends is stopped by the time limit") {
    const std::string path = editedRules(dir, "tall_thin_ratio(1.5).", "tall_thin_ratio(1.5).\n:- repeat, fail.");
    ReasonerOptions options;
    options.ruleTimeLimit = 0.3;
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""}, options);
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("loading the rules file") && Catch::Contains("did not finish"));
  }
  SECTION("a region with infinite or absurd extents is rejected") {
    const Diagnostic d =
        refusedTargetRegion("compute_target_region(_, region(r, box(0, 0, 0, H, H, H))) :- H is inf, !.");
    CHECK_THAT(d.message, Catch::Contains("finite"));
  }
  SECTION("objects_in_target_region naming something that is not in the scene") {
    const std::string path = editedRules(dir, "objects_in_target_region(region(_, Box), Objects) :-",
                                         "objects_in_target_region(_, [ghost, 42]) :- !.\n"
                                         "objects_in_target_region(region(_, Box), Objects) :-");
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("ghost") && Catch::Contains("not an individual"));
  }
  // Whatever failed before, the engine still answers the next call.
  const ManipulationKnowledge km = reason(*clutteredScene(), shippedConfig());
  CHECK(km.inTargetRegion("target"));
}

TEST_CASE("text a rule writes to user_output goes to stderr, never into kpmp's stdout", "[knowledge]") {
  const std::string dir = scratchDir("user_output");
  // Prolog's user_output, a stream of its own on descriptor 1, and a child process's stdout.
  const std::string path = editedRules(
      dir, "    gripper(G),\n",
      "    gripper(G), format(user_output, \"from a rule~n\", []),\n"
      "    stream_property(S1, file_no(1)), format(S1, \"from a rule~n\", []), flush_output(S1),\n"
      "    shell('echo from a rule'),\n");
  // stdout is a pipe to this test's own process in CTest: redirect it to a file around the call.
  const std::string captured = dir + "/stdout.txt";
  std::fflush(stdout);
  const int saved = ::dup(1);
  FILE* file = std::fopen(captured.c_str(), "w");
  REQUIRE(file);
  ::dup2(::fileno(file), 1);
  const ManipulationKnowledge km = reason(*clutteredScene(), KnowledgeConfig{kOntology, path, ""});
  std::fflush(stdout);
  ::dup2(saved, 1);
  ::close(saved);
  std::fclose(file);
  CHECK(km.inTargetRegion("target"));
  CHECK(readFile(captured).find("from a rule") == std::string::npos);
}

TEST_CASE("the shipped example individuals file carries a manipulation constraint",
          "[knowledge][shipped]") {
  RunConfig run = loadRun(kSource + "/configs/runs/scenario1.yaml");
  run.knowledge.individuals = kSource + "/configs/knowledge/scenario1_individuals.owl";
  const ManipulationKnowledge km = reason(run);
  const ManipulationKnowledge fromScene = reason(loadRun(kSource + "/configs/runs/scenario1.yaml"));
  CHECK(km.objectsInTargetRegion == fromScene.objectsInTargetRegion);
  const ObjectKnowledge* blocker = km.find("blocker");
  REQUIRE(blocker);
  REQUIRE(blocker->regions.size() == 1);
  CHECK(blocker->regions.front().rule == "asserted_manipulation_constraint");
  CHECK(km.find("wall")->regions.empty());
}

TEST_CASE("a literal of the individuals file that is not a number is reported at its line",
          "[knowledge][errors]") {
  const std::string good = "<kpmp:hasLength rdf:datatype=\"&xsd;double\">0.15</kpmp:hasLength>";
  const std::string owl = readFile(kExampleIndividuals);
  const auto line = 1 + std::count(owl.begin(), owl.begin() + static_cast<std::ptrdiff_t>(owl.find(good)), '\n');
  // "NaN" and "INF" too: SWI-Prolog's RDF store silently replaced them by an earlier literal's
  // number (a 1 cm half extent became 15 cm), so they are refused in the file's text.
  for (const char* bad : {"long", "NaN", "-INF", "0x1p-3"}) {
    INFO("literal " << bad);
    const std::string path = editedIndividuals(
        scratchDir("literals"),
        {{good, std::string("<kpmp:hasLength rdf:datatype=\"&xsd;double\">") + bad + "</kpmp:hasLength>"}});
    const Diagnostic d = expectError(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                                     KnowledgeConfig{kOntology, kRules, path});
    CHECK(d.file == path);
    CHECK(d.key == "knowledge.individuals");
    CHECK(d.line == line);
    CHECK_THAT(d.message, Catch::Contains("kpmp:hasLength") && Catch::Contains(bad));
  }
}

TEST_CASE("an individual whose role contradicts the scene's is rejected in the individuals file",
          "[knowledge][errors]") {
  const std::string path =
      editedIndividuals(scratchDir("roles"), {{"<kpmp:FixedObject rdf:about=\"#wall\">",
                                               "<kpmp:ManipulatableObject rdf:about=\"#wall\">"},
                                              {"</kpmp:FixedObject>", "</kpmp:ManipulatableObject>"}});
  const Diagnostic d = expectError(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                                   KnowledgeConfig{kOntology, kRules, path});
  CHECK(d.file == path);
  CHECK_THAT(d.message, Catch::Contains("'wall'") && Catch::Contains("FixedObject"));
}

TEST_CASE("an individual whose shape or pose disagrees with its scene object is rejected at its line",
          "[knowledge][errors]") {
  // The rules would compute K_m for another geometry than the one the physics simulates.
  const auto scene = loadRun(kSource + "/configs/runs/scenario1.yaml").scene;
  const std::string dir = scratchDir("geometry");
  const std::string radius = "<kpmp:hasRadius rdf:datatype=\"&xsd;double\">0.025</kpmp:hasRadius>";
  {
    const Diagnostic d = expectError(
        *scene, KnowledgeConfig{kOntology, kRules,
                                editedIndividuals(dir, {{radius, "<kpmp:hasRadius rdf:datatype=\"&xsd;double\">0.05</kpmp:hasRadius>"}})});
    CHECK(d.line > 0);
    CHECK_THAT(d.message, Catch::Contains("hasRadius") && Catch::Contains("'target'") && Catch::Contains("0.025") &&
                              Catch::Contains("scenario1.yaml:"));
  }
  {
    const Diagnostic d = expectError(
        *scene, KnowledgeConfig{kOntology, kRules,
                                editedIndividuals(dir, {{"<kpmp:hasPositionX rdf:datatype=\"&xsd;double\">0.72</kpmp:hasPositionX>",
                                                         "<kpmp:hasPositionX rdf:datatype=\"&xsd;double\">0.62</kpmp:hasPositionX>"}})});
    CHECK_THAT(d.message, Catch::Contains("hasPositionX") && Catch::Contains("'target'"));
  }
  {
    const Diagnostic d = expectError(
        *scene, KnowledgeConfig{kOntology, kRules,
                                editedIndividuals(dir, {{"<kpmp:hasShapeType>cylinder</kpmp:hasShapeType>",
                                                         "<kpmp:hasShapeType>box</kpmp:hasShapeType>"}})});
    CHECK_THAT(d.message, Catch::Contains("hasShapeType") && Catch::Contains("is a cylinder"));
  }
  {
    // A mass 100 times the scene's: the physics pushes a 0.3 kg box the rules think weighs 30 kg.
    const std::string path = editedIndividuals(dir, {{"<kpmp:hasMass rdf:datatype=\"&xsd;double\">0.3</kpmp:hasMass>",
                                                      "<kpmp:hasMass rdf:datatype=\"&xsd;double\">30</kpmp:hasMass>"}});
    const Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, kRules, path});
    // At the property's own line, not where the individual's description begins (the parser's).
    const std::string text = readFile(path);
    const auto at = text.find(">30</kpmp:hasMass>");
    REQUIRE(at != std::string::npos);
    CHECK(d.line == 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
    CHECK_THAT(d.message, Catch::Contains("hasMass") && Catch::Contains("'blocker'"));
  }
  // Within the tolerances (a millimetre, a centimetre) the file's own values are used.
  CHECK_NOTHROW(reason(*scene, KnowledgeConfig{kOntology, kRules,
                                               editedIndividuals(dir, {{radius, "<kpmp:hasRadius rdf:datatype=\"&xsd;double\">0.0255</kpmp:hasRadius>"}})}));
}

TEST_CASE("two individuals with the name of one scene object are rejected", "[knowledge][errors]") {
  const std::string path = editedIndividuals(scratchDir("two_names"), {{"<kpmp:hasName>wall</kpmp:hasName>",
                                                                        "<kpmp:hasName>blocker</kpmp:hasName>"}});
  const Diagnostic d = expectError(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                                   KnowledgeConfig{kOntology, kRules, path});
  CHECK(d.file == path);
  CHECK_THAT(d.message, Catch::Contains("#box7") && Catch::Contains("#wall") && Catch::Contains("\"blocker\""));
}

TEST_CASE("an individual with two values of a functional property is rejected", "[knowledge][errors]") {
  // The wall would be named after two scene objects; the rules read whichever name comes first.
  const std::string dir = scratchDir("functional");
  const std::string path = editedIndividuals(
      dir, {{"<kpmp:hasName>wall</kpmp:hasName>", "<kpmp:hasName>wall</kpmp:hasName>\n    <kpmp:hasName>blocker</kpmp:hasName>"}});
  const int line = lineOf(readFile(path), "<kpmp:hasName>blocker</kpmp:hasName>\n    <kpmp:hasShapeType>box</kpmp:hasShapeType>\n    <kpmp:hasSizeX rdf:datatype=\"&xsd;double\">0.12");
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  // The RDF store knows the line of the element describing an individual, not of each property.
  CHECK(d.line > 0);
  CHECK(d.line <= line);
  CHECK_THAT(d.message, Catch::Contains("kpmp:hasName") && Catch::Contains("FunctionalProperty") &&
                            Catch::Contains("\"wall\"") && Catch::Contains("\"blocker\""));
  // One value written twice, or as another text of the same number, is one value.
  const std::string radius = "<kpmp:hasRadius rdf:datatype=\"&xsd;double\">0.025</kpmp:hasRadius>";
  CHECK_NOTHROW(reason(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                       KnowledgeConfig{kOntology, kRules,
                                       editedIndividuals(dir, {{radius, radius + "<kpmp:hasRadius rdf:datatype=\"&xsd;double\">0.0250</kpmp:hasRadius>"}})}));
}

TEST_CASE("two scene objects resolved to one individual are rejected", "[knowledge][errors]") {
  // 'blocker' by the wall's kpmp:hasName, 'wall' by the IRI's local name: one individual, two bodies.
  const std::string path = editedIndividuals(scratchDir("one_individual"),
                                             {{"<kpmp:hasName>blocker</kpmp:hasName>", ""},
                                              {"<kpmp:hasName>wall</kpmp:hasName>", "<kpmp:hasName>blocker</kpmp:hasName>"}});
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  CHECK_THAT(d.message, Catch::Contains("'blocker'") && Catch::Contains("'wall'") && Catch::Contains("#wall"));
}

TEST_CASE("an individual of two unrelated shape classes is rejected", "[knowledge][errors]") {
  const std::string tall = "<rdf:type rdf:resource=\"http://kpmp.org/ontology/kpmp.owl#TallThinObject\"/>";
  const std::string path = editedIndividuals(
      scratchDir("two_shapes"),
      {{tall, tall + "\n    <rdf:type rdf:resource=\"http://kpmp.org/ontology/kpmp.owl#LowWideBox\"/>"}});
  const int line = lineOf(readFile(path), "#LowWideBox");
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  CHECK(d.line > 0);
  CHECK(d.line <= line);
  CHECK_THAT(d.message, Catch::Contains("'target'") && Catch::Contains("LowWideBox") && Catch::Contains("TallThinObject"));
}

TEST_CASE("a robot individual whose gripper is not the scene's is rejected", "[knowledge][errors]") {
  // A 5 m aperture would make the target region (aperture + finger beyond the target) cover the table.
  const std::string robot =
      "  <kpmp:Robot rdf:about=\"#arm\">\n"
      "    <kpmp:hasGripper>\n"
      "      <kpmp:Gripper rdf:about=\"#arm_gripper\">\n"
      "        <kpmp:hasAperture rdf:datatype=\"&xsd;double\">5</kpmp:hasAperture>\n"
      "      </kpmp:Gripper>\n"
      "    </kpmp:hasGripper>\n"
      "  </kpmp:Robot>\n"
      "</rdf:RDF>";
  const std::string path = editedIndividuals(scratchDir("robot_gripper"), {{"</rdf:RDF>", robot}});
  const int line = lineOf(readFile(path), "<kpmp:hasAperture");
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  CHECK(d.line > 0);
  CHECK(d.line <= line);
  CHECK_THAT(d.message, Catch::Contains("hasAperture") && Catch::Contains("robot"));

  // The scene's own gripper, written out, is accepted and sizes the same target region.
  const auto scene = loadRun(kSource + "/configs/runs/scenario1.yaml").scene;
  const GripperGeometry g = gripperGeometry(*scene->robotModel);
  auto value = [](const char* property, double v) {
    std::ostringstream out;
    out.precision(17);
    out << "        <kpmp:" << property << " rdf:datatype=\"&xsd;double\">" << v << "</kpmp:" << property << ">\n";
    return out.str();
  };
  const std::string same = "  <kpmp:Robot rdf:about=\"#arm\">\n    <kpmp:hasGripper>\n      <kpmp:Gripper rdf:about=\"#arm_gripper\">\n" +
                           value("hasAperture", scene->robot.gripperOpening) + value("hasMaxAperture", g.maxAperture) +
                           value("hasFingerLength", g.fingerLength) + value("hasFingerWidth", g.fingerWidth) +
                           value("hasFingerThickness", g.fingerThickness) +
                           "      </kpmp:Gripper>\n    </kpmp:hasGripper>\n  </kpmp:Robot>\n</rdf:RDF>";
  const ManipulationKnowledge withRobot =
      reason(*scene, KnowledgeConfig{kOntology, kRules, editedIndividuals(scratchDir("robot_gripper_same"), {{"</rdf:RDF>", same}})});
  const ManipulationKnowledge fromScene = reason(*scene, KnowledgeConfig{kOntology, kRules, kExampleIndividuals});
  CHECK(withRobot.objectsInTargetRegion == fromScene.objectsInTargetRegion);
  CHECK(withRobot.targetRegion.halfExtents.isApprox(fromScene.targetRegion.halfExtents, 1e-9));
}

TEST_CASE("an asserted manipulation region that is no region of a manipulatable object is rejected in the individuals file",
          "[knowledge][errors]") {
  const std::string half = "<kpmp:hasHalfExtentX rdf:datatype=\"&xsd;double\">0.01</kpmp:hasHalfExtentX>";
  const std::string centre = "<kpmp:hasCentreX rdf:datatype=\"&xsd;double\">-0.03</kpmp:hasCentreX>";
  const std::string dir = scratchDir("asserted_regions");
  {
    // A negative half extent: the error used to blame the rules file.
    const std::string path = editedIndividuals(dir, {{half, "<kpmp:hasHalfExtentX rdf:datatype=\"&xsd;double\">-0.01</kpmp:hasHalfExtentX>"}});
    const Diagnostic d = individualsError(path);
    CHECK(d.file == path);
    CHECK(d.line > 0);
    CHECK_THAT(d.message, Catch::Contains("hasHalfExtentX") && Catch::Contains("'blocker'"));
  }
  {
    // A region below 1 mm along every axis: a point no push can hit, which left the blocker
    // silently untouchable (exit 0).
    auto extent = [](char axis, const std::string& v) {
      return std::string("<kpmp:hasHalfExtent") + axis + " rdf:datatype=\"&xsd;double\">" + v + "</kpmp:hasHalfExtent" + axis + ">";
    };
    for (const std::string tiny : {"0", "1e-300"}) {
      const std::string path = editedIndividuals(
          dir, {{extent('X', "0.01"), extent('X', tiny)}, {extent('Y', "0.06"), extent('Y', tiny)},
                {extent('Z', "0.03"), extent('Z', tiny)}});
      const Diagnostic d = individualsError(path);
      CHECK(d.file == path);
      CHECK(d.line > 0);
      CHECK_THAT(d.message, Catch::Contains("'blocker'") && Catch::Contains("below 1 mm along every axis"));
    }
    // One zero axis is a face region, which pushes can hit.
    const ManipulationKnowledge face = reason(
        *loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
        KnowledgeConfig{kOntology, kRules, editedIndividuals(dir, {{extent('X', "0.01"), extent('X', "0")}})});
    CHECK_FALSE(face.objectsInTargetRegion.empty());
  }
  {
    // A centre 5 m from the box (regions are in the object's frame).
    const std::string path = editedIndividuals(dir, {{centre, "<kpmp:hasCentreX rdf:datatype=\"&xsd;double\">5</kpmp:hasCentreX>"}});
    const Diagnostic d = individualsError(path);
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("'blocker'") && Catch::Contains("x axis"));
  }
  {
    // A region on the fixed wall: the rules dropped it without a word.
    const std::string region =
        "    <kpmp:hasManipulationRegion>\n      <kpmp:ManipulationRegion rdf:about=\"#wall_face\">\n"
        "        <kpmp:hasCentreX rdf:datatype=\"&xsd;double\">0</kpmp:hasCentreX>\n"
        "      </kpmp:ManipulationRegion>\n    </kpmp:hasManipulationRegion>\n  </kpmp:FixedObject>";
    const std::string path = editedIndividuals(dir, {{"  </kpmp:FixedObject>", region}});
    const Diagnostic d = individualsError(path);
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("'wall'") && Catch::Contains("FixedObject") && Catch::Contains("wall_face"));
  }
}

TEST_CASE("a negative mass on a fixed object in the individuals file is rejected at its line", "[knowledge][errors]") {
  // A fixed object's mass is not used, but -5 kg is a slip all the same: it was accepted.
  const std::string path = editedIndividuals(
      scratchDir("fixed_mass"),
      {{"  </kpmp:FixedObject>", "    <kpmp:hasMass rdf:datatype=\"&xsd;double\">-5</kpmp:hasMass>\n  </kpmp:FixedObject>"}});
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  const std::string text = readFile(path);
  CHECK(d.line == 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find(">-5</kpmp:hasMass>")), '\n'));
  CHECK_THAT(d.message, Catch::Contains("'wall'") && Catch::Contains("hasMass"));
}

TEST_CASE("a kpmp property the ontology does not declare is rejected at its line with the one meant",
          "[knowledge][errors]") {
  // Nothing reads a misspelt property: the value (or the user's manipulation constraint) was
  // dropped without a word, and the rules went on with their defaults.
  const std::string good = "<kpmp:hasLength rdf:datatype=\"&xsd;double\">0.15</kpmp:hasLength>";
  const std::string path = editedIndividuals(
      scratchDir("undeclared_property"),
      {{good, "<kpmp:hasLenght rdf:datatype=\"&xsd;double\">0.15</kpmp:hasLenght>"}});
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  CHECK(d.key == "knowledge.individuals");
  const std::string text = readFile(path);
  CHECK(d.line == 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find("<kpmp:hasLenght")), '\n'));
  CHECK_THAT(d.message, Catch::Contains("kpmp:hasLenght is not a property the ontology declares") &&
                            Catch::Contains("did you mean kpmp:hasLength?"));
}

TEST_CASE("a robot with a continuous joint is described without position limits", "[knowledge]") {
  // Its +-infinite limits have no xsd:double literal; they used to overflow in the bridge.
  auto scene = clutteredScene();
  std::string urdf = readFile(kSource + "/configs/robots/kuka_lwr_gripper.urdf");
  const std::string from = "<joint name=\"lwr_joint_7\" type=\"revolute\">";
  const auto at = urdf.find(from);
  REQUIRE(at != std::string::npos);
  urdf.replace(at, from.size(), "<joint name=\"lwr_joint_7\" type=\"continuous\">");
  scene->robotModel = RobotModel::fromUrdfString(urdf, "continuous.urdf");
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  CHECK(km.targetRegionRule == "target_box_gripper_reach");
}

TEST_CASE("kpmp knowledge prints K_m as JSON and exits 2 on bad knowledge", "[knowledge][cli]") {
  const char* env = std::getenv("KPMP_CLI");
  const std::string cli = env && *env ? env : std::string(KPMP_BINARY_DIR) + "/apps/kpmp/kpmp";
  REQUIRE(fs::exists(cli));
  const std::string dir = scratchDir("cli");
  const std::string out = dir + "/out.json";
  const std::string err = dir + "/err.txt";

  const int ok = std::system((cli + " knowledge " + kSource +
                              "/configs/runs/scenario3.yaml --json > " + out + " 2> " + err)
                                 .c_str());
  REQUIRE(WEXITSTATUS(ok) == 0);
  const auto j = nlohmann::json::parse(readFile(out));
  CHECK(j["target_region"]["rule"] == "target_box_gripper_reach");
  CHECK(j["target_region"]["frame"] == "world");
  bool sawTallThin = false;
  for (const auto& o : j["objects"]) {
    if (o["role"] == "fixed") CHECK(o["regions"].empty());
    for (const auto& r : o["regions"]) {
      CHECK(r["frame"] == "object");
      if (o["class"] == "TallThinObject") {
        sawTallThin = true;
        const double top = r["centre"][2].get<double>() + r["half_extents"][2].get<double>();
        CHECK(top <= 1e-12);
      }
    }
  }
  CHECK(sawTallThin);

  // The same run with a broken rules file: exit 2, the file named on stderr.
  const std::string rules = editedRules(dir, "tall_thin_ratio(1.5).", "tall_thin_ratio(1.5.");
  std::string runText = readFile(kSource + "/configs/runs/scenario3.yaml");
  const std::string from =
      "knowledge: {ontology: ../knowledge/kpmp.owl, rules: ../knowledge/reasoning.pl}";
  const auto at = runText.find(from);
  REQUIRE(at != std::string::npos);
  runText.replace(at, from.size(),
                  "knowledge: {ontology: " + kOntology + ", rules: " + rules + "}");
  const auto sceneAt = runText.find("../scenes/");
  REQUIRE(sceneAt != std::string::npos);
  runText.replace(sceneAt, 10, kSource + "/configs/scenes/");
  const std::string badRun = writeFile(dir, "bad_run.yaml", runText);
  const int bad = std::system((cli + " knowledge " + badRun + " > " + out + " 2> " + err).c_str());
  CHECK(WEXITSTATUS(bad) == 2);
  CHECK_THAT(readFile(err), Catch::Contains(rules) && Catch::Contains("Syntax error"));
}

TEST_CASE("object names never clash with the table's or the robot's individuals", "[knowledge]") {
  auto scene = clutteredScene();
  const ManipulationKnowledge reference = reason(*scene, shippedConfig());
  scene->objects[scene->findObject("blocker")].name = "table";
  scene->objects[scene->findObject("bottle")].name = scene->robotModel->name() + "/gripper";
  const ManipulationKnowledge km = reason(*scene, shippedConfig());
  CHECK(km.find("table")->objectClass == "LowWideBox");
  CHECK(km.find("table")->regions.size() == reference.find("blocker")->regions.size());
  CHECK(km.find(scene->robotModel->name() + "/gripper")->objectClass == "TallThinObject");
  CHECK(km.targetRegion.halfExtents.isApprox(reference.targetRegion.halfExtents));
  CHECK(km.objectsInTargetRegion.size() == reference.objectsInTargetRegion.size());
}

TEST_CASE("the reasoner may be called from another thread than the first", "[knowledge]") {
  auto scene = clutteredScene();
  const ManipulationKnowledge here = reason(*scene, shippedConfig());
  ManipulationKnowledge there;
  std::thread worker([&] { there = reason(*scene, shippedConfig()); });
  worker.join();
  CHECK(there.objectsInTargetRegion == here.objectsInTargetRegion);
  CHECK(there.targetRegion.halfExtents.isApprox(here.targetRegion.halfExtents));
}

TEST_CASE("shipped runs give sensible K_m", "[knowledge][shipped]") {
  std::vector<std::string> runs;
  for (const auto& entry : fs::directory_iterator(kSource + "/configs/runs"))
    if (entry.path().extension() == ".yaml") runs.push_back(entry.path().string());
  std::sort(runs.begin(), runs.end());
  REQUIRE_FALSE(runs.empty());
  for (const std::string& path : runs) {
    INFO(path);
    const RunConfig run = loadRun(path);
    const ManipulationKnowledge km = reason(run);
    const SceneDescription& scene = *run.scene;
    const ObjectDescription& target = scene.objects[scene.targetIndex()];
    CHECK(km.targetRegion.contains(target.pose.position));
    CHECK(km.inTargetRegion(target.name));
    REQUIRE(km.objects.size() == scene.objects.size());
    for (const ObjectDescription& o : scene.objects) {
      INFO(o.name);
      const ObjectKnowledge* ok = km.find(o.name);
      REQUIRE(ok);
      if (o.role == BodyRole::Fixed) {
        CHECK(ok->regions.empty());
        CHECK_FALSE(km.inTargetRegion(o.name));
      } else {
        CHECK(km.inTargetRegion(o.name) == km.targetRegion.overlaps(worldAabb(o)));
      }
      if (o.role == BodyRole::Manipulatable) CHECK_FALSE(ok->regions.empty());
      if (ok->objectClass == "TallThinObject")
        for (const auto& r : ok->regions) CHECK(regionTop(r) <= 1e-12);
      for (const auto& r : ok->regions) CHECK_FALSE(r.rule.empty());
    }
  }
}

TEST_CASE("an individuals file with a UTF-8 byte-order mark reads as without one", "[knowledge]") {
  // A BOM is XML; SWI-Prolog's parsers read it as text before the root element and refused it.
  const auto run = loadRun(kSource + "/configs/runs/scenario1.yaml");
  const std::string dir = scratchDir("bom");
  const std::string bom = writeFile(dir, "individuals.owl", "\xEF\xBB\xBF" + readFile(kExampleIndividuals));
  const ManipulationKnowledge withBom = reason(*run.scene, KnowledgeConfig{kOntology, kRules, bom});
  const ManipulationKnowledge without = reason(*run.scene, KnowledgeConfig{kOntology, kRules, kExampleIndividuals});
  CHECK(withBom.objectsInTargetRegion == without.objectsInTargetRegion);
  CHECK(withBom.targetRegion.halfExtents.isApprox(without.targetRegion.halfExtents, 1e-12));
  REQUIRE(withBom.objects.size() == without.objects.size());
  for (std::size_t i = 0; i < without.objects.size(); ++i) {
    CHECK(withBom.objects[i].name == without.objects[i].name);
    CHECK(withBom.objects[i].objectClass == without.objects[i].objectClass);
    CHECK(withBom.objects[i].regions.size() == without.objects[i].regions.size());
  }
}

TEST_CASE("a UTF-16 individuals file is refused as such", "[knowledge][errors]") {
  // The prescan of entities and numeric literals reads UTF-8; SWI-Prolog said "Illegal entity".
  std::string utf16 = "\xFF\xFE";
  for (char c : readFile(kExampleIndividuals)) {
    utf16 += c;
    utf16 += '\0';
  }
  const std::string path = writeFile(scratchDir("utf16"), "individuals.owl", utf16);
  const Diagnostic d = individualsError(path);
  CHECK(d.file == path);
  CHECK(d.key == "knowledge.individuals");
  CHECK_THAT(d.message, Catch::Contains("is UTF-16") && Catch::Contains("UTF-8"));
}

TEST_CASE("a property the rules need and an individual lacks is reported in the individuals file at that individual",
          "[knowledge][errors]") {
  const std::string half = "        <kpmp:hasHalfExtentZ rdf:datatype=\"&xsd;double\">0.03</kpmp:hasHalfExtentZ>\n";
  const std::string path = editedIndividuals(scratchDir("missing_property"), {{half, ""}});
  const Diagnostic d = expectError(*loadRun(kSource + "/configs/runs/scenario1.yaml").scene,
                                   KnowledgeConfig{kOntology, kRules, path});
  CHECK(d.file == path);
  CHECK(d.key == "knowledge.individuals");
  // The line SWI-Prolog's RDF/XML parser gives its statements: the top-level description that
  // holds it (box7's, which nests its region).
  CHECK(d.line == lineOf(readFile(path), "<kpmp:ManipulatableObject rdf:about=\"#box7\">"));
  CHECK_THAT(d.message, Catch::Contains("box7_push_face has no kpmp:hasHalfExtentZ"));
}

TEST_CASE("rules that change the working directory or install a message hook are refused and the process is left as it was",
          "[knowledge][errors]") {
  const std::string dir = scratchDir("process_state");
  auto scene = clutteredScene();
  const std::string cwd = std::filesystem::current_path().string();
  // The working directory: kpmp resolves --out and the next files against it.
  const std::string moves = editedRules(dir, ":- use_module(library(lists)).\n",
                                        ":- use_module(library(lists)).\n:- working_directory(_, '/').\n", "cwd.pl");
  Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, moves, ""});
  CHECK(d.file == moves);
  CHECK_THAT(d.message, Catch::Contains("working directory"));
  CHECK(std::filesystem::current_path().string() == cwd);
  // A message hook that swallows every message hid a syntax error later in the same file, and
  // in every rules file read after it.
  const std::string hook = editedRules(
      dir, ":- use_module(library(lists)).\n",
      ":- use_module(library(lists)).\n:- asserta((user:message_hook(_, _, _) :- true)).\nfoo(( :- bar.\n", "hook.pl");
  d = expectError(*scene, KnowledgeConfig{kOntology, hook, ""});
  CHECK(d.file == hook);
  const std::string broken = editedRules(dir, ":- use_module(library(lists)).\n",
                                         ":- use_module(library(lists)).\nfoo(( :- bar.\n", "broken.pl");
  d = expectError(*scene, KnowledgeConfig{kOntology, broken, ""});
  CHECK(d.file == broken);
  CHECK(d.line > 0);
}

TEST_CASE("rules answering with an unbound object or with regions on a fixed object or the target are refused",
          "[knowledge][errors]") {
  const std::string dir = scratchDir("rule_answers");
  auto scene = clutteredScene();
  const std::string unbound = editedRules(dir, "objects_in_target_region(region(_, Box), Objects) :-",
                                          "objects_in_target_region(_, [_]) :- !.\n"
                                          "objects_in_target_region(region(_, Box), Objects) :-",
                                          "unbound.pl");
  Diagnostic d = expectError(*scene, KnowledgeConfig{kOntology, unbound, ""});
  CHECK(d.file == unbound);
  CHECK_THAT(d.message, Catch::Contains("unbound variable"));
  for (const char* role : {"FixedObject", "TargetObject"}) {
    INFO(role);
    const std::string clause = std::string("compute_manipulation_regions(O, [region(r, box(0, 0, 0, 0.1, 0.1, 0.1))]) :-\n"
                                           "    rdfs_individual_of(O, kpmp:'") + role + "'), !.\n";
    const std::string path = editedRules(dir, "compute_manipulation_regions(O, []) :-\n    rdfs_individual_of(O, kpmp:'FixedObject'), !.\n",
                                         clause + "compute_manipulation_regions(O, []) :-\n    rdfs_individual_of(O, kpmp:'FixedObject'), !.\n",
                                         std::string(role) + ".pl");
    d = expectError(*scene, KnowledgeConfig{kOntology, path, ""});
    CHECK(d.file == path);
    CHECK_THAT(d.message, Catch::Contains("which the robot may never touch"));
  }
}
