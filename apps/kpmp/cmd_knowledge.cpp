// kpmp knowledge RUN.yaml [--json]: run the reasoning process (paper Alg. 1) for a run and print
// K_m as the planner will get it: the target region, the objects in it, each object's class and
// manipulation regions, and the rule that produced each.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "apps/kpmp/commands.h"
#include "apps/kpmp/option_checks.h"
#include "core/error.h"
#include "core/run_config.h"
#include "knowledge/reasoner.h"

namespace kpmp::cli {

namespace {

std::string num(double value, int digits = 3) {
  if (std::abs(value) < 0.5 * std::pow(10.0, -digits)) value = 0.0;  // no "-0.000"
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string vec(const Vec3& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

nlohmann::ordered_json jvec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// A region box of an object, placed in the world at the object's pose.
Box toWorld(const Box& local, const Pose& objectPose) {
  Box world;
  world.pose = objectPose * local.pose;
  world.halfExtents = local.halfExtents;
  return world;
}

const char* noRegionReason(BodyRole role) {
  switch (role) {
    case BodyRole::Fixed:
      return "fixed: never touched";
    case BodyRole::Target:
      return "target: never pushed";
    default:
      return "the rules gave none";
  }
}

nlohmann::ordered_json toJson(const RunConfig& run, const ManipulationKnowledge& km) {
  const SceneDescription& scene = *run.scene;
  nlohmann::ordered_json j;
  j["run"] = run.sourcePath;
  j["scene"] = scene.name;
  j["ontology"] = run.knowledge.ontology;
  j["rules"] = run.knowledge.rules;
  j["individuals"] = run.knowledge.individuals;
  j["target_region"] = {{"rule", km.targetRegionRule},
                        {"frame", "world"},
                        {"centre", jvec(km.targetRegion.pose.position)},
                        {"half_extents", jvec(km.targetRegion.halfExtents)}};
  j["objects_in_target_region"] = km.objectsInTargetRegion;
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (const ObjectKnowledge& ok : km.objects) {
    const int index = scene.findObject(ok.name);
    const ObjectDescription& o = scene.objects[static_cast<std::size_t>(index)];
    nlohmann::ordered_json regions = nlohmann::ordered_json::array();
    for (const ManipulationRegion& r : ok.regions) {
      const Box w = toWorld(r.box, o.pose);
      const Quat q = w.pose.orientation;
      regions.push_back({{"rule", r.rule},
                         {"frame", "object"},
                         {"centre", jvec(r.box.pose.position)},
                         {"half_extents", jvec(r.box.halfExtents)},
                         {"world",
                          {{"centre", jvec(w.pose.position)},
                           {"orientation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
                           {"half_extents", jvec(w.halfExtents)},
                           {"aabb_half_extents", jvec(w.aabbHalfExtents())}}}});
    }
    objects.push_back({{"name", ok.name},
                       {"role", toString(o.role)},
                       {"class", ok.objectClass},
                       {"in_target_region", km.inTargetRegion(ok.name)},
                       {"regions", regions}});
  }
  j["objects"] = objects;
  return j;
}

void printText(const RunConfig& run, const ManipulationKnowledge& km) {
  const SceneDescription& scene = *run.scene;
  std::cout << "K_m for " << run.sourcePath << "\n"
            << "  scene " << scene.name << ", ontology " << run.knowledge.ontology << "\n"
            << "  rules " << run.knowledge.rules << "\n";
  if (!run.knowledge.individuals.empty())
    std::cout << "  individuals " << run.knowledge.individuals << "\n";
  std::cout << "\ntarget region (world frame; rule " << km.targetRegionRule << "):\n"
            << "  centre " << vec(km.targetRegion.pose.position) << " m, half extents "
            << vec(km.targetRegion.halfExtents) << " m\n";
  // Fixed objects never move: in the target region they still carry no uncertainty (planner).
  std::string fixedIn;
  std::cout << "\nobjects in the target region (carry pose uncertainty):";
  for (const std::string& n : km.objectsInTargetRegion) {
    const int i = scene.findObject(n);
    if (i >= 0 && scene.objects[static_cast<std::size_t>(i)].role == BodyRole::Fixed)
      fixedIn += ' ' + n;
    else
      std::cout << ' ' << n;
  }
  if (!fixedIn.empty()) std::cout << "\nfixed objects in the target region (no uncertainty: they never move):" << fixedIn;
  std::cout << "\n\nobjects (manipulation regions: centre and half extents in m; object frame, "
               "then world)\n";
  for (const ObjectKnowledge& ok : km.objects) {
    const ObjectDescription& o = scene.objects[static_cast<std::size_t>(scene.findObject(ok.name))];
    std::cout << "  " << ok.name << ": " << toString(o.role) << ", class " << ok.objectClass
              << (km.inTargetRegion(ok.name) ? ", in the target region" : "") << "\n";
    if (ok.regions.empty()) {
      std::cout << "    no manipulation regions (" << noRegionReason(o.role) << ")\n";
      continue;
    }
    for (const ManipulationRegion& r : ok.regions) {
      const Box w = toWorld(r.box, o.pose);
      std::cout << "    " << r.rule << ": object " << vec(r.box.pose.position) << " +- "
                << vec(r.box.halfExtents) << "; world " << vec(w.pose.position) << " +- "
                << vec(w.aabbHalfExtents()) << " (bounding box)\n";
    }
  }
}

}  // namespace

CommandRunner addKnowledgeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "knowledge", "Run the reasoning process (ontology + Prolog rules) and print K_m");
  auto runPath = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto timeLimit = std::make_shared<double>(ReasonerOptions{}.ruleTimeLimit);
  cmd->add_option("run", *runPath, "Run file (configs/runs/*.yaml)")->required();
  cmd->add_flag("--json", *json, "Print K_m as JSON");
  cmd->add_option("--rule-time-limit", *timeLimit, "Seconds each rule call may take")
      ->check(positiveFinite(3600));
  auto memoryLimit = std::make_shared<std::size_t>(ReasonerOptions{}.memoryLimit >> 20);
  cmd->add_option("--rule-memory-limit", *memoryLimit, "MB the reasoning may grow kpmp by")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  return [runPath, json, timeLimit, memoryLimit]() {
    const RunConfig run = loadRun(*runPath);
    ReasonerOptions options;
    options.ruleTimeLimit = *timeLimit;
    options.memoryLimit = *memoryLimit << 20;
    options.exitOnOverrun = true;  // a command never hangs on bad rules
    const ManipulationKnowledge km = reason(run, options);
    if (*json)
      std::cout << toJson(run, km).dump(2) << "\n";
    else
      printText(run, km);
    return kExitOk;
  };
}

}  // namespace kpmp::cli
