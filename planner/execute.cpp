// executePlan: open-loop replay of a plan from perturbed initial states, in any engine.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "planner/context.h"
#include "planner/plan_run.h"

namespace kpmp {
namespace {
constexpr std::uint64_t kTagExecution = 0x45584543ULL;
static_assert(SeparatedDraw::kMaxDraws == ExecutionReport::kMaxStartDraws, "one limit on start draws");
}  // namespace

ExecutionReport executePlan(const Plan& plan, const RunConfig& runIn, const ManipulationKnowledge& km,
                            const ExecutionOptions& options) {
  if (!runIn.scene || !runIn.scene->robotModel) throw Error("executePlan: the run has no loaded scene");
  if (options.trials < 1) throw Error("execute: --trials must be >= 1");
  if (options.sigma && !(*options.sigma >= 0.0)) throw Error("execute: --sigma must be >= 0");
  const std::string scenePath = runIn.scene->sourcePath;
  // The plan file named in errors about its content ("plan" for one made in memory).
  const std::string planFile = plan.sourcePath.empty() ? "plan" : plan.sourcePath;
  // No hash would silently skip the check below: a plan for another scene would replay.
  if (plan.sceneHash.empty() && !scenePath.empty())
    throw Error(Diagnostic{planFile, 0, 0, "scene.hash",
                           "the plan records no scene hash, so it cannot be checked against the scene " + scenePath +
                               "; re-plan"});
  if (!plan.sceneHash.empty() && !scenePath.empty()) {
    const std::string now = fileHash(scenePath);
    if (now != plan.sceneHash) {
      // Another scene file (--run naming another run) is not an edit of the plan's own.
      std::error_code ec;
      const bool same = plan.scenePath.empty() || std::filesystem::equivalent(plan.scenePath, scenePath, ec);
      throw Error(Diagnostic{
          scenePath, 0, 0, "",
          same ? "scene file changed since the plan " + planFile + " was made (hash " + now + ", plan has " +
                     plan.sceneHash + "); re-plan"
               : "is not the scene the plan " + planFile + " was made for (" + plan.scenePath +
                     ", hash " + plan.sceneHash + "; this one has " + now +
                     "); pass --run with the run file the plan was made with, or re-plan"});
    }
  }
  // The URDF is a file of its own: a robot with other masses or limits is another problem.
  const std::string urdfPath = runIn.scene->robot.urdfPath;
  // No hash would skip the check as a missing scene hash would (a plan of an earlier kpmp, or
  // one whose robot_hash and content_hash were deleted): it could replay on another robot.
  if (plan.robotHash.empty() && !urdfPath.empty())
    throw Error(Diagnostic{planFile, 0, 0, "scene.robot_hash",
                           "the plan records no hash of the robot's URDF, so it cannot be checked against " +
                               urdfPath + "; re-plan"});
  if (!plan.robotHash.empty() && !urdfPath.empty()) {
    const std::string now = fileHash(urdfPath);
    if (now != plan.robotHash)
      throw Error(Diagnostic{urdfPath, 0, 0, "",
                             "the robot's URDF changed since the plan " + planFile + " was made (hash " + now +
                                 ", plan has " + plan.robotHash + "); re-plan"});
  }
  // K_m is reasoned again from the run's knowledge files: with other rules (or another ontology
  // or individuals file) the replay would be judged by regions the plan was not made for.
  bool runHasKnowledge = false;
  for (const auto& [key, file] : runIn.knowledge.files()) runHasKnowledge = runHasKnowledge || !file->empty();
  if (plan.knowledgeHashes.empty() && runHasKnowledge)
    throw Error(Diagnostic{planFile, 0, 0, "knowledge_hashes",
                           "the plan records no knowledge file hashes, so the run's ontology and rules cannot be "
                           "checked against those it was made with; re-plan"});
  if (!plan.knowledgeHashes.empty()) {
    for (const auto& [key, file] : runIn.knowledge.files()) {
      const auto recorded = plan.knowledgeHashes.find(key);
      const std::string what = std::string(key) + " file";
      if (recorded == plan.knowledgeHashes.end()) {
        if (!file->empty())
          throw Error(Diagnostic{*file, 0, 0, "",
                                 "the run reasons with this " + what + ", but the plan " + planFile +
                                     " was made without one; re-plan"});
        continue;
      }
      if (file->empty())
        throw Error(Diagnostic{planFile, 0, 0, std::string("knowledge_hashes.") + key,
                               "the plan records the hash of its " + what + ", but the run names none; re-plan, or "
                               "pass --run with the run it was made with"});
      const std::string now = fileHash(*file);
      if (now != recorded->second)
        throw Error(Diagnostic{*file, 0, 0, "",
                               what + " changed since the plan " + planFile + " was made (hash " + now + ", plan has " +
                                   recorded->second + "), so K_m may differ; re-plan"});
    }
  }
  // The plan's resolved parameters (time step, tolerances) with the run's scene.
  RunConfig run = plan.config;
  run.scene = runIn.scene;
  run.sourcePath = runIn.sourcePath;
  run.scenePath = runIn.scenePath;
  const std::string engine = options.engine ? *options.engine : plan.engine;
  run.engine = engine;
  PlanningContext context(run, km, options.engines, engine, std::max(1, options.threads));

  const SceneDescription& scene = *run.scene;
  const double positionSigma = options.sigma ? *options.sigma : scene.uncertainty.positionSigma;
  const double yawSigma = options.sigma ? *options.sigma : scene.uncertainty.yawSigma;
  const UncertaintyRegion region =
      context.uncertainty().initialRegion(context.startState(), positionSigma, yawSigma);
  const BodyId target = context.checker().target();
  for (std::size_t i = 0; i < plan.edges.size(); ++i)
    if (plan.edges[i].control.size() != context.controlLimits().size())
      throw Error(Diagnostic{planFile, 0, 0, "edges[" + std::to_string(i) + "].control",
                             "has " + std::to_string(plan.edges[i].control.size()) +
                                 " joint velocities, the robot of the scene " + std::to_string(context.controlLimits().size()) +
                                 " arm joints"});
  // No planner makes a control faster than the URDF allows (the run's velocity_scale of it):
  // a faster one is an edited plan, and would only blow the simulation up.
  for (std::size_t i = 0; i < plan.edges.size(); ++i)
    for (std::size_t j = 0; j < plan.edges[i].control.size(); ++j) {
      const double limit = context.controlLimits()[j] / run.planner.velocityScale;
      const double u = plan.edges[i].control[j];
      if (!(std::abs(u) <= limit * (1.0 + 1e-9))) {
        char text[160];  // %g: a control of 1e300 was printed with all of its 301 digits
        std::snprintf(text, sizeof text, "is %.6g rad/s, beyond the joint's URDF velocity limit %.6g rad/s (an edited plan file?)",
                      u, limit);
        throw Error(Diagnostic{planFile, 0, 0, "edges[" + std::to_string(i) + "].control[" + std::to_string(j) + "]", text});
      }
    }

  ExecutionReport report;
  report.engine = engine;
  report.trials = options.trials;
  report.results.resize(static_cast<std::size_t>(options.trials));
  std::vector<WorldState> buffers(static_cast<std::size_t>(context.pool().size() * 2));
  // Overlaps the scene itself has (touching objects authored a little into each other) are not
  // the draw's doing: only new ones make a draw impossible (separated_draw.h).
  const SeparatedDraw& draw = context.separatedDraw();
  const Overlaps nominalOverlaps = draw.centreOverlaps(context.pool().world(0), context.startState(), region);

  context.pool().parallelFor(static_cast<std::size_t>(options.trials), [&](std::size_t t, int worker) {
    TrialResult& r = report.results[t];
    WorldState& a = buffers[static_cast<std::size_t>(worker * 2)];
    WorldState& b = buffers[static_cast<std::size_t>(worker * 2 + 1)];
    if (options.includeNominal && t == 0) {
      a = context.startState();
    } else {
      // The true world has no interpenetrating bodies: such draws are drawn again.
      Rng rng(streamSeed(options.seed, t, 0, kTagExecution));
      r.redraws = draw.sample(context.pool().world(worker), context.startState(), region, nominalOverlaps, rng, a);
    }
    const Pose reference = a.bodies[static_cast<std::size_t>(target)].pose;
    ProfileCounters& counters = context.counters()[static_cast<std::size_t>(worker)];
    IPhysicsWorld& world = context.pool().world(worker);
    int taskEdge = -1, taskStep = -1, guardEdge = -1, guardStep = -1;
    Validity guard = Validity::Valid;
    for (std::size_t e = 0; e < plan.edges.size() && r.task == Validity::Valid; ++e) {
      // Each control starts with a restore of the current state, exactly as during planning
      // (it resets engine caches; it is not feedback: the state is the one the replay reached).
      // The replay goes on past a planning guard so both judges' verdicts come from one run.
      const ControlOutcome o = propagateControl(world, context.checker(), a, plan.edges[e].control,
                                                plan.edges[e].steps, reference, nullptr, b, counters,
                                                nullptr, Rules::Task);
      std::swap(a, b);
      if (o.validity == Validity::Valid && plan.edges[e].q.size() == a.q.size())
        for (std::size_t j = 0; j < a.q.size(); ++j)
          r.jointDrift = std::max(r.jointDrift, std::abs(a.q[j] - plan.edges[e].q[j]));
      if (o.guard != Validity::Valid && guard == Validity::Valid) {
        guard = o.guard;
        guardEdge = static_cast<int>(e);
        guardStep = o.guardStep;
      }
      if (o.validity != Validity::Valid) {
        r.task = o.validity;
        taskEdge = static_cast<int>(e);
        taskStep = o.steps - 1;
        // The world still holds that step's contacts: which pair made the failure, if one did.
        for (const Contact& c : world.contacts())
          if (context.checker().checkContact(a, c, Rules::Task) == o.validity) {
            r.taskContact = context.bodies()[c.a].name + " / " + context.bodies()[c.b].name;
            break;
          }
      }
    }
    r.finalEndEffector = context.endEffector(a);
    r.finalStateHash = a.hash();
    if (r.task == Validity::Valid) {
      // The true target pose is known in simulation: success is whether the gripper could close
      // on it, not whether the open-loop TCP landed within R_goal's tolerance of the true pose.
      const bool reached = context.goal().graspable(
          r.finalEndEffector, a.bodies[static_cast<std::size_t>(target)].pose, a.fingers);
      if (!reached) r.task = Validity::GoalNotReached;
    }
    // A guard broken no later than the task's failure is what every rule stops at first (at the
    // same step propagateControl records a guard only when every rule's check returned it).
    const bool guardFirst = guard != Validity::Valid &&
                            (r.task == Validity::Valid || r.task == Validity::GoalNotReached ||
                             std::make_pair(guardEdge, guardStep) <= std::make_pair(taskEdge, taskStep));
    r.rules = guardFirst ? guard : r.task;
    const bool byRules = options.judge == Rules::All;
    r.outcome = byRules ? r.rules : r.task;
    r.failedEdge = byRules && guardFirst ? guardEdge : taskEdge;
    r.failedStep = byRules && guardFirst ? guardStep : taskStep;
  });

  report.judge = options.judge;
  for (const auto& r : report.results) {
    if (r.redraws > 0) ++report.redrawnTrials;
    if (r.redraws >= ExecutionReport::kMaxStartDraws) ++report.overlappingStarts;
    for (auto [verdict, tally] : {std::pair{r.task, &report.task}, std::pair{r.rules, &report.rules}}) {
      if (verdict == Validity::Valid) ++tally->successes;
      else ++tally->failures[toString(verdict)];
    }
  }
  const ExecutionVerdicts& headline = options.judge == Rules::All ? report.rules : report.task;
  report.successes = headline.successes;
  report.failures = headline.failures;
  report.successRate = static_cast<double>(report.successes) / report.trials;
  const auto ci = wilsonInterval(report.successes, report.trials);
  report.ciLow = ci.first;
  report.ciHigh = ci.second;
  return report;
}

}  // namespace kpmp
