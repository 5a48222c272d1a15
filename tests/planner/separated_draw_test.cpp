#include <catch2/catch.hpp>

#include "core/error.h"
#include "planner/plan_run.h"
#include "planner/separated_draw.h"
#include "tests/planner/harness.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {

/// makeFreeScene with a fixed wall (a box 0.30 x 0.04 x 0.20) beside the target, its near face
/// `gap` m from the target's side (y > 0); the scene's sigma is 2 cm, so a fifth of the target's
/// raw draws put it into the wall.
std::shared_ptr<SceneDescription> wallBesideTarget(double gap, double positionSigma = 0.02) {
  auto scene = makeFreeScene();
  scene->uncertainty.positionSigma = positionSigma;
  ObjectDescription wall;
  wall.name = "wall";
  wall.role = BodyRole::Fixed;
  wall.shape = Shape::box(Vec3(0.30, 0.04, 0.20));
  wall.pose = Pose(Vec3(0.72, 0.025 + gap + 0.02, scene->table.topHeight() + 0.10), Quat::Identity());
  scene->objects.push_back(wall);
  return scene;
}

struct DrawFixture {
  SceneHandle scene;
  BodyTable bodies;
  MockWorld world;
  UncertaintyModel model;
  SeparatedDraw draw;
  WorldState mean;
  UncertaintyRegion region;

  explicit DrawFixture(SceneHandle s)
      : scene(s), bodies(*s), world(s, PhysicsOptions{0.01}), model({bodies.target()}),
        draw(model, bodies), mean(world.state()),
        region(model.initialRegion(mean, s->uncertainty.positionSigma, s->uncertainty.yawSigma)) {}
};

}  // namespace

TEST_CASE("a draw that puts the target into a fixed wall is drawn again until it touches nothing new",
          "[separated_draw]") {
  DrawFixture f(wallBesideTarget(0.015));
  REQUIRE(f.draw.overlaps(f.world, f.mean).empty());
  Rng rng(11);
  WorldState out;
  int redrawn = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const int refused = f.draw.sample(f.world, f.mean, f.region, {}, rng, out);
    REQUIRE(refused < SeparatedDraw::kMaxDraws);
    REQUIRE(f.draw.overlaps(f.world, out).empty());
    if (refused > 0) ++redrawn;
  }
  // P(y > 1.5 cm) for y ~ N(0, 2 cm) is 0.23; the wall's corner adds a little (yawed AABBs).
  CHECK(redrawn > 0.15 * n);
  CHECK(redrawn < 0.35 * n);
}

TEST_CASE("a draw that overlaps nothing is the uncertainty model's own draw from the same stream",
          "[separated_draw]") {
  DrawFixture f(wallBesideTarget(0.5));
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng a(seed), b(seed);
    WorldState separated, raw;
    CHECK(f.draw.sample(f.world, f.mean, f.region, {}, a, separated) == 0);
    f.model.sampleState(f.mean, f.region, b, raw);
    CHECK(separated.hash() == raw.hash());
  }
}

TEST_CASE("an overlap the region's centre has itself does not make its draws refused", "[separated_draw]") {
  // The wall authored 5 mm into the target: every draw near the wall keeps that pair (the mock's
  // contacts all have a depth of 1 mm, so no draw deepens it).
  DrawFixture f(wallBesideTarget(-0.005, 0.001));
  const Overlaps centre = f.draw.centreOverlaps(f.world, f.mean, f.region);
  REQUIRE(centre.size() == 1);
  CHECK(centre[0].a == f.bodies.target());
  CHECK(centre[0].b == f.bodies.find("wall"));
  Rng rng(3);
  WorldState out;
  for (int i = 0; i < 200; ++i) REQUIRE(f.draw.sample(f.world, f.mean, f.region, centre, rng, out) == 0);
  // Without the centre's overlaps every draw is refused, and the last of kMaxDraws is kept.
  CHECK(f.draw.sample(f.world, f.mean, f.region, {}, rng, out) == SeparatedDraw::kMaxDraws);
}

TEST_CASE("an engine that cannot check the centre allows nothing and a draw it cannot check counts as overlapping",
          "[separated_draw]") {
  DrawFixture f(wallBesideTarget(0.5));
  f.world.setDetectHook([](const WorldState&) { throw Error("collision pass failed"); });
  CHECK_THROWS_AS(f.draw.overlaps(f.world, f.mean), Error);
  // Planning goes on: the centre's overlaps are none, not an error.
  CHECK(f.draw.centreOverlaps(f.world, f.mean, f.region).empty());
  Rng rng(3);
  WorldState out;
  CHECK(f.draw.sample(f.world, f.mean, f.region, {}, rng, out) == SeparatedDraw::kMaxDraws);
  // Only the centre's pass (the first) fails: the centre allows nothing, and the draws are
  // checked on their own.
  int passes = 0;
  f.world.setDetectHook([&](const WorldState&) {
    if (passes++ == 0) throw Error("collision pass failed");
  });
  CHECK(f.draw.centreOverlaps(f.world, f.mean, f.region).empty());
  CHECK(f.draw.sample(f.world, f.mean, f.region, {}, rng, out) == 0);
}

TEST_CASE("the draws are centred on the region's mean, not on the node's own pose", "[separated_draw]") {
  // The node's nominal target is clear of the wall, but Alg. 3's mean (where draws are centred)
  // lies in it: the overlap is the centre's, so its draws are not refused for it.
  DrawFixture f(wallBesideTarget(0.015, 0.001));
  UncertaintyRegion region = f.region;
  region.objects[0].mean.y() += 0.02;
  REQUIRE(f.draw.overlaps(f.world, f.mean).empty());
  const Overlaps centre = f.draw.centreOverlaps(f.world, f.mean, region);
  REQUIRE(centre.size() == 1);
  Rng rng(5);
  WorldState out;
  for (int i = 0; i < 50; ++i) REQUIRE(f.draw.sample(f.world, f.mean, region, centre, rng, out) == 0);
}

TEST_CASE("confidence trials start from separated draws: no trial starts with the target in a wall",
          "[separated_draw][krrt][confidence]") {
  auto scene = wallBesideTarget(0.015);
  const RunConfig run = makeRun(scene);
  const auto km = makeKnowledge(*scene);
  REQUIRE(km.inTargetRegion("target"));
  KrrtSettings settings;
  settings.confidenceSamples = 500;
  KrrtHarness h(run, km, mockRegistry(), 2, settings);
  const std::vector<double> still(7, 0.0);
  const auto conf = h.krrt->confidenceIndex(*h.krrt->root(), still, 5, 0);
  REQUIRE(conf.nearTrials.size() == 500);
  // A fifth of raw draws would start inside the wall.
  for (const WorldState* s : conf.nearTrials)
    REQUIRE(h.context->separatedDraw().overlaps(h.context->pool().world(0), *s).empty());
}

TEST_CASE("a plan counts the trial starts it drew again (the same from any thread count) and the time drawing took", "[separated_draw][krrt]") {
  // sigma 1 cm (R_goal has no room for 2 cm) and a 5 mm gap: a third of raw draws touch the wall.
  RunConfig run = makeRun(wallBesideTarget(0.005, 0.01));
  run.planner.maxIterations = 30;
  const auto km = makeKnowledge(*run.scene);
  auto plan = [&](int threads) {
    PlanOptions options;
    options.engines = mockRegistry();
    options.threads = threads;
    return planRun(run, km, options);
  };
  const Plan one = plan(1), two = plan(2);
  CHECK(one.stats.refusedDraws > 0);
  CHECK(two.stats.refusedDraws == one.stats.refusedDraws);
  // The time is profiled beside the engine's, restore's and validity's (not inside them).
  CHECK(one.stats.drawSeconds > 0.0);
  CHECK(one.stats.drawSeconds < one.stats.cpuSeconds);
}
