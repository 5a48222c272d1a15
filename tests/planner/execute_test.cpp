#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>

#include "core/body_table.h"
#include "planner/plan_run.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
/// `scene` (the mock world's) planned from makeRun(scene) with 3000 iterations.
Plan mockPlan(SceneHandle scene, std::uint64_t seed) {
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  run.planner.seed = seed;
  PlanOptions options;
  options.engines = mockRegistry();
  options.threads = 2;
  return planRun(run, makeKnowledge(*scene), options);
}

/// A plan that reaches R_goal in `scene`, made from makeRun(scene).
Plan solvedPlan(SceneHandle scene, std::uint64_t seed = 1) {
  Plan plan = mockPlan(scene, seed);
  REQUIRE(plan.stats.solved);
  return plan;
}


/// `scene`'s knowledge with the blocker's manipulation regions gone: every touch of it breaks a
/// planning guard.
ManipulationKnowledge withoutBlockerRegions(const SceneDescription& scene) {
  ManipulationKnowledge strict = makeKnowledge(scene);
  for (auto& o : strict.objects)
    if (o.name == "blocker") o.regions.clear();
  return strict;
}

ExecutionOptions nominalTrial(Rules judge);

/// A solved plan of the blocked scene whose nominal replay touches the blocker (without the
/// blocker's manipulation regions it breaks that guard): the first such seed, so that the tests
/// below do not depend on which plan a planner change makes of seed 1.
Plan pushingPlan(SceneHandle scene) {
  const RunConfig run = makeRun(scene);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Plan plan = mockPlan(scene, seed);
    if (!plan.stats.solved) continue;
    const auto r = executePlan(plan, run, withoutBlockerRegions(*scene), nominalTrial(Rules::All));
    if (r.results.at(0).outcome == Validity::OutsideManipulationRegion) return plan;
  }
  FAIL("no seed of 1-10 gives a solved plan that pushes the blocker");
  return {};
}

/// One nominal trial with the mock engine, judged by `judge`.
ExecutionOptions nominalTrial(Rules judge) {
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 1;
  options.includeNominal = true;
  options.judge = judge;
  return options;
}
}  // namespace

TEST_CASE("the nominal replay reproduces the planned states and reaches the goal", "[execute]") {
  auto scene = makeFreeScene();
  const Plan plan = solvedPlan(scene);
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 1;
  options.includeNominal = true;
  const ExecutionReport report = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  REQUIRE(report.results.size() == 1);
  CHECK(report.results[0].outcome == Validity::Valid);
  CHECK(report.results[0].finalStateHash == plan.edges.back().stateHash);
  CHECK(report.successes == 1);
}

TEST_CASE("execution under perturbation counts failures and gives a Wilson interval", "[execute]") {
  auto scene = makeFreeScene();
  const Plan plan = solvedPlan(scene);
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 40;
  options.threads = 2;
  // A 5 cm sigma moves the target far beyond the aperture in most trials.
  options.sigma = 0.05;
  const ExecutionReport wide = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  CHECK(wide.trials == 40);
  int counted = wide.successes;
  for (const auto& [reason, n] : wide.failures) counted += n;
  CHECK(counted == 40);
  CHECK(wide.successes < 40);
  CHECK(wide.ciLow <= wide.successRate);
  CHECK(wide.ciHigh >= wide.successRate);
  // A failure made by a contact names the two bodies; the others name none.
  int contacts = 0;
  for (const TrialResult& t : wide.results) {
    const bool byContact = t.task == Validity::RobotHitTarget || t.task == Validity::RobotHitFixed ||
                           t.task == Validity::ObjectHitTarget || t.task == Validity::SelfCollision;
    INFO(toString(t.task) << " " << t.taskContact);
    CHECK(byContact == !t.taskContact.empty());
    if (t.task == Validity::RobotHitTarget) CHECK_THAT(t.taskContact, Catch::Contains("target") && Catch::Contains(" / "));
    contacts += byContact;
  }
  CHECK(contacts > 0);
  // Same seed, other thread count: same report.
  options.threads = 1;
  const ExecutionReport again = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  CHECK(again.successes == wide.successes);
  CHECK(again.failures == wide.failures);
  // Zero sigma: every trial is the nominal one.
  options.sigma = 0.0;
  const ExecutionReport exact = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  CHECK(exact.successes == 40);
}

TEST_CASE("execute refuses a plan whose scene file changed", "[execute]") {
  const std::string path = std::string(KPMP_BINARY_DIR) + "/planner_test_scene.yaml";
  {
    std::ofstream out(path);
    out << "# stands in for the scene file\n";
  }
  auto scene = makeFreeScene();
  scene->sourcePath = path;
  const Plan plan = solvedPlan(scene);
  CHECK_FALSE(plan.sceneHash.empty());
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 2;
  CHECK_NOTHROW(executePlan(plan, makeRun(scene), makeKnowledge(*scene), options));
  {
    std::ofstream out(path, std::ios::app);
    out << "# edited\n";
  }
  CHECK_THROWS_AS(executePlan(plan, makeRun(scene), makeKnowledge(*scene), options), Error);
  try {
    executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  } catch (const Error& e) {
    CHECK_THAT(e.diagnostics().front().message, Catch::Contains("changed since the plan"));
  }
  // Another scene file (a --run for another scene) is named as such, not as an edit.
  const std::string other = std::string(KPMP_BINARY_DIR) + "/planner_test_other_scene.yaml";
  std::ofstream(other) << "# another scene\n";
  auto elsewhere = makeFreeScene();
  elsewhere->sourcePath = other;
  try {
    executePlan(plan, makeRun(elsewhere), makeKnowledge(*elsewhere), options);
    FAIL("a plan for another scene was executed");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().file == other);
    CHECK_THAT(e.diagnostics().front().message,
               Catch::Contains("is not the scene the plan") && Catch::Contains(path) && Catch::Contains("--run"));
  }
  std::remove(other.c_str());
  std::remove(path.c_str());
}

namespace {
/// The first diagnostic of executing `plan` once in the mock world; fails the test if it runs.
Diagnostic executeError(const Plan& plan, const std::shared_ptr<SceneDescription>& scene) {
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 1;
  try {
    executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  } catch (const Error& e) {
    return e.diagnostics().front();
  }
  FAIL("the plan was executed");
  return {};
}
}  // namespace

TEST_CASE("execute refuses a plan without a scene hash for a run with a scene file", "[execute]") {
  const std::string path = std::string(KPMP_BINARY_DIR) + "/planner_test_nohash_scene.yaml";
  std::ofstream(path) << "# stands in for the scene file\n";
  auto scene = makeFreeScene();
  scene->sourcePath = path;
  Plan plan = solvedPlan(scene);
  plan.sceneHash.clear();  // no hash: the changed-scene check cannot be made
  plan.sourcePath = "edited_plan.json";
  const Diagnostic d = executeError(plan, scene);
  CHECK(d.file == "edited_plan.json");
  CHECK(d.key == "scene.hash");
  std::remove(path.c_str());
}

TEST_CASE("execute names the plan file and edges[i].control when a control does not fit the robot", "[execute]") {
  auto scene = makeFreeScene();
  Plan plan = solvedPlan(scene);
  REQUIRE_FALSE(plan.edges.empty());
  const std::size_t last = plan.edges.size() - 1;
  plan.edges[last].control.pop_back();
  plan.sourcePath = "six_joints.json";
  const Diagnostic d = executeError(plan, scene);
  INFO(d.format());
  CHECK(d.file == "six_joints.json");
  CHECK(d.key == "edges[" + std::to_string(last) + "].control");
  CHECK(d.message.find(std::to_string(plan.edges[last].control.size()) + " joint velocities") != std::string::npos);
}

TEST_CASE("execute refuses a control faster than the URDF allows and names it", "[execute]") {
  auto scene = makeFreeScene();
  Plan plan = solvedPlan(scene);
  REQUIRE_FALSE(plan.edges.empty());
  plan.sourcePath = "edited.json";
  plan.edges[0].control[2] = 1e300;
  const Diagnostic d = executeError(plan, scene);
  INFO(d.format());
  CHECK(d.file == "edited.json");
  CHECK(d.key == "edges[0].control[2]");
  CHECK(d.message.find("URDF velocity limit") != std::string::npos);
  CHECK(d.message.find("is 1e+300 rad/s") != std::string::npos);  // not its 301 digits
}

TEST_CASE("execute refuses a plan whose knowledge files changed, or that the run's files do not match",
          "[execute]") {
  const std::string rules = std::string(KPMP_BINARY_DIR) + "/planner_test_rules.pl";
  const std::string ontology = std::string(KPMP_BINARY_DIR) + "/planner_test_ontology.owl";
  std::ofstream(rules) << "% stands in for the rules\n";
  std::ofstream(ontology) << "<!-- stands in for the ontology -->\n";
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.knowledge.rules = rules;
  run.knowledge.ontology = ontology;
  run.planner.maxIterations = 3000;
  PlanOptions planning;
  planning.engines = mockRegistry();
  const Plan plan = planRun(run, makeKnowledge(*scene), planning);
  REQUIRE(plan.stats.solved);
  REQUIRE(plan.knowledgeHashes.size() == 2);
  CHECK(plan.knowledgeHashes.at("rules") == fileHash(rules));
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 1;
  CHECK_NOTHROW(executePlan(plan, run, makeKnowledge(*scene), options));
  auto diagnostic = [&](const RunConfig& r) {
    try {
      executePlan(plan, r, makeKnowledge(*scene), options);
    } catch (const Error& e) {
      return e.diagnostics().front();
    }
    FAIL("the plan was executed");
    return Diagnostic{};
  };
  SECTION("edited rules") {
    std::ofstream(rules, std::ios::app) << "% edited\n";
    const Diagnostic d = diagnostic(run);
    CHECK(d.file == rules);
    CHECK_THAT(d.message, Catch::Contains("changed since the plan"));
  }
  SECTION("a run with an individuals file the plan was not made with") {
    RunConfig other = run;
    other.knowledge.individuals = ontology;
    CHECK(diagnostic(other).file == ontology);
  }
  SECTION("a plan that records no knowledge hashes") {
    Plan bare = plan;
    bare.knowledgeHashes.clear();
    try {
      executePlan(bare, run, makeKnowledge(*scene), options);
      FAIL("the plan was executed");
    } catch (const Error& e) {
      CHECK(e.diagnostics().front().key == "knowledge_hashes");
    }
  }
  SECTION("a run without the rules file the plan records") {
    RunConfig other = run;
    other.knowledge.rules.clear();
    CHECK(diagnostic(other).key == "knowledge_hashes.rules");
  }
  std::remove(rules.c_str());
  std::remove(ontology.c_str());
}

TEST_CASE("the task judge replays past a broken planning guard and both verdicts are reported", "[execute]") {
  auto scene = makeBlockedScene();
  const RunConfig run = makeRun(scene);
  const Plan plan = pushingPlan(scene);
  // The plan pushes the blocker (it ends elsewhere). With its manipulation regions gone every
  // touch breaks a guard, yet the task holds.
  REQUIRE((plan.edges.back().objects[1].mean.position - scene->objects[1].pose.position).norm() > 1e-3);
  const ManipulationKnowledge strict = withoutBlockerRegions(*scene);
  ExecutionOptions options = nominalTrial(Rules::Task);
  const ExecutionReport task = executePlan(plan, run, strict, options);
  REQUIRE(task.results.size() == 1);
  CHECK(task.results[0].task == Validity::Valid);
  CHECK(task.results[0].rules == Validity::OutsideManipulationRegion);
  CHECK(task.results[0].outcome == Validity::Valid);
  CHECK(task.results[0].finalStateHash == plan.edges.back().stateHash);
  CHECK(task.successes == 1);
  CHECK(task.rules.successes == 0);
  CHECK(task.rules.failures.at("outside_manipulation_region") == 1);
  options.judge = Rules::All;
  const ExecutionReport rules = executePlan(plan, run, strict, options);
  CHECK(rules.results[0].outcome == Validity::OutsideManipulationRegion);
  CHECK(rules.results[0].failedEdge >= 0);
  CHECK(rules.successes == 0);
  CHECK(rules.task.successes == 1);
  CHECK(rules.failures == task.rules.failures);
}

namespace {
/// A mock engine that shoves the target 30 cm to the side, clear of the robot's path, in the one
/// step that ends at `time`.
EngineRegistry shoveTargetAt(double time) {
  EngineRegistry registry;
  registry.add("mock", [time](SceneHandle scene, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(scene, options);
    const BodyId target = BodyTable(*scene).target();
    const double halfStep = 0.5 * options.timeStep;
    world->setStepHook([=](WorldState& s, int) {
      if (std::abs(s.time - time) < halfStep) s.bodies[static_cast<std::size_t>(target)].pose.position.y() -= 0.3;
    });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  return registry;
}
}  // namespace

TEST_CASE("every rule's verdict is where a replay stopping at the first rule broken stops, before, at and after "
          "the task's failure",
          "[execute]") {
  auto scene = makeBlockedScene();
  const RunConfig run = makeRun(scene);
  const Plan plan = pushingPlan(scene);
  const ManipulationKnowledge strict = withoutBlockerRegions(*scene);
  ExecutionOptions options = nominalTrial(Rules::All);
  const TrialResult guarded = executePlan(plan, run, strict, options).results[0];
  REQUIRE(guarded.outcome == Validity::OutsideManipulationRegion);
  // The time at the end of the guard's step.
  int stepsBefore = guarded.failedStep + 1;
  for (int e = 0; e < guarded.failedEdge; ++e) stepsBefore += plan.edges[static_cast<std::size_t>(e)].steps;
  const double dt = run.physics.timeStep;
  const double guardTime = plan.start.time + stepsBefore * dt;

  struct Case {
    int stepsAfterGuard;  ///< when the target is shoved (a task failure), relative to the guard's step
    Validity rules;       ///< the first rule broken
  };
  for (const Case c : {Case{-3, Validity::TargetMoved}, Case{0, Validity::OutsideManipulationRegion},
                       Case{4, Validity::OutsideManipulationRegion}}) {
    INFO("target shoved " << c.stepsAfterGuard << " steps after the guard");
    options.engines = shoveTargetAt(guardTime + c.stepsAfterGuard * dt);
    options.judge = Rules::All;
    const ExecutionReport byRules = executePlan(plan, run, strict, options);
    options.judge = Rules::Task;
    const ExecutionReport byTask = executePlan(plan, run, strict, options);
    const TrialResult& r = byRules.results[0];
    const TrialResult& t = byTask.results[0];
    CHECK(r.rules == c.rules);
    CHECK(r.outcome == c.rules);
    CHECK(t.task == Validity::TargetMoved);
    CHECK(t.outcome == Validity::TargetMoved);
    CHECK(t.rules == r.rules);
    // Where each judge fails: the guard's step, or the shove's.
    const bool guardFirst = c.rules == Validity::OutsideManipulationRegion;
    if (guardFirst) {
      CHECK(r.failedEdge == guarded.failedEdge);
      CHECK(r.failedStep == guarded.failedStep);
    }
    int shoveSteps = stepsBefore + c.stepsAfterGuard;
    int edge = 0;
    while (shoveSteps > plan.edges[static_cast<std::size_t>(edge)].steps)
      shoveSteps -= plan.edges[static_cast<std::size_t>(edge++)].steps;
    CHECK(t.failedEdge == edge);
    CHECK(t.failedStep == shoveSteps - 1);
    if (!guardFirst) {
      CHECK(r.failedEdge == edge);
      CHECK(r.failedStep == shoveSteps - 1);
    }
  }
}

TEST_CASE("execute refuses a plan whose robot URDF changed, and the plan file keeps the URDF's hash", "[execute]") {
  // The scene file names the URDF: heavier links or weaker motors left the scene's hash alone,
  // and a plan replayed on another robot.
  const std::string urdf = std::string(KPMP_BINARY_DIR) + "/planner_test_robot.urdf";
  std::ofstream(urdf) << "<!-- stands in for the URDF -->\n";
  const std::string scenePath = std::string(KPMP_BINARY_DIR) + "/planner_test_robot_scene.yaml";
  std::ofstream(scenePath) << "# stands in for the scene file\n";
  auto scene = makeFreeScene();
  scene->sourcePath = scenePath;
  scene->robot.urdfPath = urdf;
  const Plan plan = solvedPlan(scene);
  REQUIRE_FALSE(plan.robotHash.empty());
  const std::string planPath = std::string(KPMP_BINARY_DIR) + "/planner_test_robot_plan.json";
  writePlanJson(plan, planPath);
  CHECK(readPlanJson(planPath).robotHash == plan.robotHash);
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 1;
  CHECK_NOTHROW(executePlan(plan, makeRun(scene), makeKnowledge(*scene), options));
  std::ofstream(urdf, std::ios::app) << "<!-- edited -->\n";
  const Diagnostic d = executeError(plan, scene);
  CHECK(d.file == urdf);
  CHECK_THAT(d.message, Catch::Contains("the robot's URDF changed since the plan"));
  // A plan without the hash (robot_hash and content_hash deleted from its file, or a plan of an
  // earlier kpmp) cannot be checked: refused too, naming the key.
  Plan bare = plan;
  bare.robotHash.clear();
  const Diagnostic unchecked = executeError(bare, scene);
  CHECK(unchecked.key == "scene.robot_hash");
  CHECK_THAT(unchecked.message, Catch::Contains("records no hash of the robot's URDF"));
  std::remove(urdf.c_str());
  std::remove(scenePath.c_str());
  std::remove(planPath.c_str());
}

namespace {
/// A mock engine whose first arm joint lags `lag` rad behind its command at every step: an arm
/// that pushes and is held back a little, as a real engine's is.
EngineRegistry laggingArm(double lag) {
  EngineRegistry registry;
  registry.add("mock", [lag](SceneHandle scene, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(scene, options);
    world->setStepHook([=](WorldState& s, int) { s.q[0] -= lag; });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  return registry;
}
}  // namespace

TEST_CASE("a replay reports how far its arm drifted from the plan's joints", "[execute]") {
  auto scene = makeFreeScene();
  const Plan plan = solvedPlan(scene);
  ExecutionOptions options;
  options.engines = mockRegistry();
  options.trials = 3;
  options.includeNominal = true;
  const ExecutionReport exact = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  // The mock's arm ignores the objects: every replay follows the plan's joints exactly.
  for (const TrialResult& t : exact.results) CHECK(t.jointDrift == 0.0);
  // Lagging joint 1 by `lag` a step, the replay's error after the edges 0..e is their steps x lag
  // (each edge starts where the last one ended).
  options.engines = laggingArm(1e-5);
  options.trials = 1;
  const ExecutionReport lagging = executePlan(plan, makeRun(scene), makeKnowledge(*scene), options);
  REQUIRE(lagging.results.size() == 1);
  int steps = 0;
  const auto& last = lagging.results[0];
  for (const auto& e : plan.edges) steps += e.steps;
  CHECK(last.jointDrift > 0.0);
  CHECK(last.jointDrift <= steps * 1e-5 * (1.0 + 1e-6));
  CHECK(last.jointDrift >= plan.edges.front().steps * 1e-5 * (1.0 - 1e-6));
}
