#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "planner/worker_pool.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using kpmp::test::MockWorld;

namespace {
WorkerPool makePool(int threads) {
  auto scene = kpmp::test::makeFreeScene();
  return WorkerPool(std::make_unique<MockWorld>(scene, PhysicsOptions{0.01}), threads);
}
}  // namespace

TEST_CASE("an ordered search decides at the first deciding item whatever the thread count and item times",
          "[worker_pool]") {
  for (int threads : {1, 2, 3}) {
    auto pool = makePool(threads);
    for (std::size_t decisive : {std::size_t{0}, std::size_t{4}, std::size_t{9}, std::size_t{12}}) {
      std::vector<int> ran(12, 0);
      std::vector<std::size_t> asked;
      const std::size_t found = pool.parallelPrefix(
          ran.size(),
          [&](std::size_t i, int) {
            // Early items slow: later ones finish first and must still wait their turn.
            std::this_thread::sleep_for(std::chrono::microseconds(i < 3 ? 3000 : 100));
            ran[i] = 1;
          },
          [&](std::size_t i) {
            asked.push_back(i);
            return i == decisive;
          });
      INFO("threads " << threads << " decisive " << decisive);
      CHECK(found == std::min(decisive, ran.size()));
      // decides() saw exactly the prefix, in order, each item after it ran.
      const std::size_t last = std::min(decisive, ran.size() - 1);
      REQUIRE(asked.size() == last + 1);
      for (std::size_t i = 0; i < asked.size(); ++i) {
        CHECK(asked[i] == i);
        CHECK(ran[i] == 1);
      }
      if (threads == 1)
        for (std::size_t i = last + 1; i < ran.size(); ++i) CHECK(ran[i] == 0);
    }
  }
}

TEST_CASE("items past the deciding one learn that they are superseded", "[worker_pool]") {
  auto pool = makePool(2);
  std::atomic<bool> started{false}, told{false};
  const auto waitFor = [](const std::function<bool()>& done) {
    for (int spin = 0; spin < 4000 && !done(); ++spin) std::this_thread::sleep_for(std::chrono::microseconds(500));
    return done();
  };
  const std::size_t found = pool.parallelPrefix(
      2,
      [&](std::size_t i, int) {
        if (i == 0) {
          // Item 1 must be running before item 0 finishes (the other worker claims it).
          waitFor([&] { return started.load(); });
          return;
        }
        started = true;
        told = waitFor([&] { return pool.superseded(1); });
      },
      [](std::size_t i) { return i == 0; });
  CHECK(found == 0);
  REQUIRE(started.load());
  CHECK(told.load());
  CHECK_FALSE(pool.superseded(0));
  // A later call starts afresh: nothing is superseded in it.
  std::vector<char> superseded(2, 1);
  pool.parallelFor(2, [&](std::size_t i, int) { superseded[i] = pool.superseded(i) ? 1 : 0; });
  CHECK(superseded == std::vector<char>{0, 0});
}

TEST_CASE("an exception past the deciding item is dropped as on one thread, one before it is rethrown",
          "[worker_pool]") {
  for (int threads : {1, 2}) {
    auto pool = makePool(threads);
    INFO("threads " << threads);
    // Item 3 throws after item 1 decided: on one thread it never runs.
    CHECK(pool.parallelPrefix(
              6,
              [](std::size_t i, int) {
                if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
                if (i == 3) throw std::runtime_error("item 3");
              },
              [](std::size_t i) { return i == 1; }) == 1);
    // decides() throwing is an item's exception too.
    CHECK_THROWS_AS(pool.parallelPrefix(
                        4, [](std::size_t, int) {},
                        [](std::size_t i) -> bool {
                          if (i == 1) throw std::runtime_error("decides 1");
                          return false;
                        }),
                    std::runtime_error);
  }
}

TEST_CASE("an ordered search rethrows what an item threw", "[worker_pool]") {
  auto pool = makePool(2);
  CHECK_THROWS_AS(pool.parallelPrefix(
                      6, [](std::size_t i, int) { if (i == 2) throw std::runtime_error("item 2"); },
                      [](std::size_t) { return false; }),
                  std::runtime_error);
  // The pool is usable after it.
  std::atomic<int> count{0};
  CHECK(pool.parallelPrefix(5, [&](std::size_t, int) { ++count; }, [](std::size_t i) { return i == 4; }) == 4);
  CHECK(count.load() == 5);
}
