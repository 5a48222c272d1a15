// A KRRT instance over a mock context, for tests that drive Alg. 4's steps one by one.
#pragma once

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>

#include "planner/krrt.h"
#include "planner/ompl_glue.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

namespace kpmp::test {

struct KrrtHarness {
  RunConfig run;
  ManipulationKnowledge km;
  std::unique_ptr<PlanningContext> context;
  ompl::control::SpaceInformationPtr si;
  ompl::base::ProblemDefinitionPtr pdef;
  std::shared_ptr<KRRT> krrt;

  KrrtHarness(RunConfig r, ManipulationKnowledge k, const EngineRegistry& engines, int threads,
              KrrtSettings settings)
      : run(std::move(r)), km(std::move(k)) {
    context = std::make_unique<PlanningContext>(run, km, engines, run.engine, threads);
    si = omplglue::makeSpaceInformation(*context, settings.seed);
    pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
    ompl::base::State* s = si->allocState();
    static_cast<const omplglue::WorldStateSpace*>(si->getStateSpace().get())->setWorld(s, context->startState());
    pdef->addStartState(s);
    si->freeState(s);
    pdef->setGoal(std::make_shared<omplglue::GraspGoal>(si, *context, Vec3(0.01, 0.01, 0.05), 1));
    krrt = std::make_shared<KRRT>(si, *context, settings);
    krrt->setProblemDefinition(pdef);
    krrt->setup();
    // Adds the root without iterating.
    krrt->solve(ompl::base::plannerAlwaysTerminatingCondition());
  }
};

}  // namespace kpmp::test
