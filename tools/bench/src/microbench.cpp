// gapf-microbench: Google Benchmark timings of the hot kernels on the SPEC complex world and on a
// 10,000-obstacle random world: force at a point (Eq. 5 totalForce), near-obstacle query, segment
// collision, nearest tree node (NearestIndex, the nanoflann k-d tree of gapf/planning/nearest_index.hpp). Prints figures only.
#include "bench.hpp"

#include "gapf/planning/potential.hpp"
#include "gapf/planning/nearest_index.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace gapf;
using namespace gapf::bench;

namespace {

const BenchScenario& scenario(int which) {
  static const BenchScenario complex = loadSpecScenario(std::string(GAPF_BENCH_SCENARIO_DIR) + "/paper-complex.json");
  static const BenchScenario r1k = makeRandomScenario(1000);
  static const BenchScenario r10k = makeRandomScenario(10000);
  return which == 0 ? complex : which == 1 ? r1k : r10k;
}

// Query points: uniform in the bounds, seeded, many enough that caches do not flatter.
std::vector<Vec3> points(const BenchScenario& s, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 t(u(rng), u(rng), u(rng));
    out.push_back(s.bounds.min + t.cwiseProduct(s.bounds.max - s.bounds.min));
  }
  return out;
}

void label(benchmark::State& state) {
  static const char* names[] = {"paper-complex", "random-1000", "random-10000"};
  state.SetLabel(names[state.range(0)]);
}

void BM_TotalForce(benchmark::State& state) {
  const auto& s = scenario(static_cast<int>(state.range(0)));
  const auto q = points(s, 4096, 1);
  std::vector<planning::NearObstacle> scratch;
  const planning::PotentialConfig cfg{};
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planning::totalForce(*s.world, q[i++ % q.size()], s.goal_W, s.safety_radius, cfg, scratch));
  }
  label(state);
}

void BM_NearObstacles(benchmark::State& state) {
  const auto& s = scenario(static_cast<int>(state.range(0)));
  const auto q = points(s, 4096, 2);
  std::vector<planning::NearObstacle> out;
  const double range = s.world->maxThreatDistance() + s.safety_radius;
  std::size_t i = 0;
  for (auto _ : state) {
    s.world->nearObstacles(q[i++ % q.size()], range, out);
    benchmark::DoNotOptimize(out.data());
  }
  label(state);
}

void BM_SegmentFree(benchmark::State& state) {
  // Segments of 1 m (an RRT step) in random directions.
  const auto& s = scenario(static_cast<int>(state.range(0)));
  const auto a = points(s, 4096, 3);
  const auto d = points(s, 4096, 4);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % a.size();
    const Vec3 dir = (d[k] - s.bounds.centre()).normalized();
    benchmark::DoNotOptimize(s.world->isSegmentFree(a[k], a[k] + dir, s.safety_radius));
  }
  label(state);
}

void BM_NearestNode(benchmark::State& state) {
  // A tree of range(0) nodes spread like an RRT's (uniform here) (the k-d tree of the RRT planners).
  const BenchScenario& s = scenario(0);
  const auto nodes = points(s, static_cast<std::size_t>(state.range(0)), 5);
  planning::detail::NearestIndex grid;
  for (std::size_t i = 0; i < nodes.size(); ++i) grid.insert(static_cast<int>(i), nodes[i]);
  const auto q = points(s, 4096, 6);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(grid.nearest(q[i++ % q.size()]));
}

}  // namespace

BENCHMARK(BM_TotalForce)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_NearObstacles)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_SegmentFree)->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_NearestNode)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000);
BENCHMARK_MAIN();
