// Speed of the matchers on the 8 m x 15 m indoor scene at 5 cm with 90-point scans (the setting
// of the paper's Figure 6): NLO-CSM against conventional CSM over the same window, and the
// kernels they are made of.

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/branch_and_bound_search.hpp"
#include "nlocsm/scan_matcher.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace {

using nlocsm::Pose2D;

struct Workload {
  nlocsm::sim::Scene scene = nlocsm::sim::indoor_scene();
  std::vector<nlocsm::PointScan> scans;
  std::vector<Pose2D> initials;

  Workload() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(0.5, 7.5), uy(0.5, 14.5), ut(-3.14159, 3.14159);
    std::uniform_real_distribution<double> dxy(-0.2, 0.2), dth(-0.1, 0.1);
    while (scans.size() < 64) {
      const Pose2D truth{ux(rng), uy(rng), ut(rng)};
      const auto cell = scene.grid.world_to_cell({truth.x, truth.y});
      // Stay in free space, 0.3 m away from walls.
      bool clear = cell.has_value();
      for (int dj = -6; clear && dj <= 6; ++dj) {
        for (int di = -6; clear && di <= 6; ++di) {
          clear = scene.grid.probability({cell->i + di, cell->j + dj}) < 0.5f;
        }
      }
      if (!clear) continue;
      scans.push_back(scene.world.simulate_scan(truth, nlocsm::sim::LaserModel{}, &rng));
      initials.push_back({truth.x + dxy(rng), truth.y + dxy(rng), truth.theta + dth(rng)});
    }
  }
};

const Workload& workload() {
  static const Workload w;
  return w;
}

// The accelerator's match unit (configuration wide) on its cycle-accurate model.
nlocsm::accel::AcceleratorConfig wide_config() {
  nlocsm::accel::AcceleratorConfig c;
  c.match_unit.enabled = true;
  c.timing.initiation_interval = 1;
  c.timing.registered_products = true;
  return c;
}

struct Frame {
  const nlocsm::PointScan& scan;
  Pose2D initial;
};

// One matcher on `grid` matching next()'s scan each iteration: on the CPU (the float engine), or
// on the match unit's model, whose clocks are reported as counters (its wall time is the
// model's, not the accelerator's): map_clocks, the map's upload (once per window, counted
// apart); frame_clocks, everything else a scan costs (its upload, the registers, the call, the
// interrupt, the host's part); busy_clocks, the calls alone; us_at_100MHz, busy_clocks at
// 100 MHz.
template <typename Next>
void run(benchmark::State& state, const nlocsm::ProbabilityGrid& grid,
         const nlocsm::MatchConfig& config, bool on_match_unit, Next next) {
  std::unique_ptr<nlocsm::accel::FixedPointEngine> engine;
  if (on_match_unit) engine = std::make_unique<nlocsm::accel::FixedPointEngine>(wide_config());
  nlocsm::accel::FixedPointEngine* unit = engine.get();
  nlocsm::ScanMatcher matcher(grid, config, std::move(engine));
  double busy = 0, frame = 0, map = 0;
  for (auto _ : state) {
    if (unit) unit->driver().reset_ledger();
    const Frame f = next();
    benchmark::DoNotOptimize(matcher.match(f.scan, f.initial).pose);
    if (!unit) continue;
    const nlocsm::accel::CycleLedger& l = unit->driver().ledger();
    busy += static_cast<double>(l.match_cycles + l.score_cycles + l.hessian_cycles);
    frame += static_cast<double>(l.total() - l.map_transfer_cycles);
    map += static_cast<double>(l.map_transfer_cycles);
  }
  state.SetItemsProcessed(state.iterations());
  if (!unit) return;
  const auto n = static_cast<double>(state.iterations());
  state.counters["busy_clocks"] = busy / n;
  state.counters["frame_clocks"] = frame / n;
  state.counters["map_clocks"] = map / n;
  state.counters["us_at_100MHz"] = busy / n / 100.0;
  state.counters["frame_us_at_100MHz"] = frame / n / 100.0;
}

// The workload's scans in turn.
void run_matcher(benchmark::State& state, const nlocsm::MatchConfig& config,
                 bool on_match_unit = false) {
  const Workload& w = workload();
  std::size_t k = 0;
  run(state, w.scene.grid, config, on_match_unit, [&] {
    const Frame f{w.scans[k], w.initials[k]};
    k = (k + 1) % w.scans.size();
    return f;
  });
}

// The frame of the paper's 8.98 ms (docs/accelerator.md): the corner scan (74 points) from the
// corner's initial pose, +-0.40 m (20 cm pooled cells: n = 2) by +-0.56 rad in 0.0175 rad steps.
void run_paper_frame(benchmark::State& state, nlocsm::MatchConfig config,
                     bool on_match_unit = false) {
  static const nlocsm::sim::Scene scene = nlocsm::sim::corner_room();
  static const nlocsm::PointScan scan = [] {
    std::mt19937_64 rng(1);
    return scene.world.simulate_scan(nlocsm::sim::corner_truth(), nlocsm::sim::LaserModel{}, &rng);
  }();
  config.window = {0.40, 32 * 0.0175, 0.0175};
  run(state, scene.grid, config, on_match_unit,
      [] { return Frame{scan, nlocsm::sim::corner_initial()}; });
}

void BM_NloCsm_FullGrid(benchmark::State& state) {
  run_matcher(state, nlocsm::full_grid_profile());
}
void BM_NloCsm_Paper_PaperFrame(benchmark::State& state) {
  run_paper_frame(state, nlocsm::paper_profile());
}
void BM_NloCsm_FullGrid_PaperFrame(benchmark::State& state) {
  run_paper_frame(state, nlocsm::full_grid_profile());
}
void BM_MatchUnit_Paper(benchmark::State& state) {
  run_matcher(state, nlocsm::paper_profile(), true);
}
void BM_MatchUnit_FullGrid(benchmark::State& state) {
  run_matcher(state, nlocsm::full_grid_profile(), true);
}
void BM_MatchUnit_Paper_PaperFrame(benchmark::State& state) {
  run_paper_frame(state, nlocsm::paper_profile(), true);
}
void BM_MatchUnit_FullGrid_PaperFrame(benchmark::State& state) {
  run_paper_frame(state, nlocsm::full_grid_profile(), true);
}

// NLO-CSM, default profile, the cases' window (+-0.25 m, +-0.12 rad, 0.0175 rad steps).
void BM_NloCsm_Default(benchmark::State& state) {
  run_matcher(state, nlocsm::default_profile());
}
// NLO-CSM, paper profile (lambda = 50 fixed iterations).
void BM_NloCsm_Paper(benchmark::State& state) {
  run_matcher(state, nlocsm::paper_profile());
}
// Conventional CSM over the same window at full resolution: 5 cm steps and an angular step that
// moves a point at 10 m by at most one cell (0.005 rad).
void BM_ConventionalCsm_FineSteps(benchmark::State& state) {
  nlocsm::MatchConfig c;
  c.algorithm = nlocsm::Algorithm::kCsm;
  c.window.angular_step_rad = 0.005;
  run_matcher(state, c);
}

// Algorithm 1 exactly as the paper writes it: for every pose of the window, sin/cos, every point
// transformed and looked up (no rotation shared between translations, no integer offsets).
// Same window and steps as BM_ConventionalCsm_FineSteps.
void BM_ConventionalCsm_AsWritten(benchmark::State& state) {
  const Workload& w = workload();
  const nlocsm::ProbabilityGrid& g = w.scene.grid;
  std::vector<nlocsm::PointScan> scans;
  for (const auto& s : w.scans) scans.push_back(nlocsm::prepare_scan(s, 100.0, 90).points);
  const double res = g.resolution(), step = 0.005;
  const int n = 5, na = 24;  // +-0.25 m, +-0.12 rad
  std::size_t k = 0;
  for (auto _ : state) {
    const Pose2D c = w.initials[k];
    double best_score = -1.0;
    Pose2D best;
    for (int ix = -n; ix <= n; ++ix) {
      for (int iy = -n; iy <= n; ++iy) {
        for (int ia = -na; ia <= na; ++ia) {
          const Pose2D l{c.x + ix * res, c.y + iy * res, c.theta + ia * step};
          const double cs = std::cos(l.theta), sn = std::sin(l.theta);
          double score = 0.0;
          for (const auto& p : scans[k]) {
            const Eigen::Vector2d s(cs * p.x() - sn * p.y() + l.x, sn * p.x() + cs * p.y() + l.y);
            if (const auto cell = g.world_to_cell(s)) score += g.probability(*cell);
          }
          if (score > best_score) {
            best_score = score;
            best = l;
          }
        }
      }
    }
    benchmark::DoNotOptimize(best);
    k = (k + 1) % w.scans.size();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CoarseSearch_PooledGrid(benchmark::State& state) {
  const Workload& w = workload();
  const nlocsm::GridPyramid pyramid(w.scene.grid, 4);
  nlocsm::PointBuffer buf;
  buf.assign(nlocsm::prepare_scan(w.scans[0], 100.0, 90).points);
  nlocsm::CorrelativeSearch search;
  for (auto _ : state) {
    benchmark::DoNotOptimize(search.search(pyramid.coarsest(), buf, w.initials[0], {}));
  }
}

// The correlative step's cost as the window grows: state.range(0) is the linear window in cm
// (750: the whole 15 m map from its middle), range(1) the angular window in mrad (3142: all
// angles), 0.0175 rad steps, cells p^4 as the default profile searches them, 90 points.
enum class Searcher { kBruteForceFull, kBruteForcePooled, kBranchAndBound };

void run_search(benchmark::State& state, Searcher searcher) {
  const Workload& w = workload();
  const nlocsm::GridPyramid pyramid(w.scene.grid, 4, 4.0);
  const nlocsm::BoundPyramid bounds(pyramid.finest());
  nlocsm::SearchWindow window;
  window.linear_window_m = static_cast<double>(state.range(0)) / 100.0;
  window.angular_window_rad = static_cast<double>(state.range(1)) / 1000.0;
  std::vector<nlocsm::PointBuffer> bufs(w.scans.size());
  for (std::size_t k = 0; k < w.scans.size(); ++k) {
    bufs[k].assign(nlocsm::prepare_scan(w.scans[k], 100.0, 90).points);
  }
  nlocsm::CorrelativeSearch brute;
  nlocsm::BranchAndBoundSearch bnb;
  std::size_t k = 0;
  double evaluated = 0.0, candidates = 0.0;
  for (auto _ : state) {
    nlocsm::CorrelativeSearchResult r;
    switch (searcher) {
      case Searcher::kBruteForceFull:
        r = brute.search(pyramid.finest(), bufs[k], w.initials[k], window);
        break;
      case Searcher::kBruteForcePooled:
        r = brute.search(pyramid.coarsest(), bufs[k], w.initials[k], window);
        break;
      case Searcher::kBranchAndBound:
        r = bnb.search(bounds, bufs[k], w.initials[k], window);
        break;
    }
    benchmark::DoNotOptimize(r.pose);
    evaluated += static_cast<double>(r.evaluated);
    candidates += static_cast<double>(r.candidates);
    k = (k + 1) % w.scans.size();
  }
  state.counters["evaluated"] = benchmark::Counter(evaluated, benchmark::Counter::kAvgIterations);
  state.counters["candidates"] = benchmark::Counter(candidates, benchmark::Counter::kAvgIterations);
}

void BM_Search_BruteForceFullResolution(benchmark::State& state) {
  run_search(state, Searcher::kBruteForceFull);
}
void BM_Search_BruteForcePooled(benchmark::State& state) {
  run_search(state, Searcher::kBruteForcePooled);
}
void BM_Search_BranchAndBound(benchmark::State& state) {
  run_search(state, Searcher::kBranchAndBound);
}

void window_sizes(benchmark::internal::Benchmark* b) {
  for (const int cm : {25, 100, 400, 750}) {
    for (const int mrad : {120, 3142}) b->Args({cm, mrad});
  }
}

void BM_HessianDerivs_90Points(benchmark::State& state) {
  const Workload& w = workload();
  const nlocsm::GridPyramid pyramid(w.scene.grid, 4);
  nlocsm::PointBuffer buf;
  buf.assign(nlocsm::prepare_scan(w.scans[0], 100.0, 90).points);
  for (auto _ : state) {
    benchmark::DoNotOptimize(nlocsm::compute_hessian_derivs(pyramid.finest(), buf, w.initials[0]));
  }
}

}  // namespace

BENCHMARK(BM_NloCsm_Default)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NloCsm_Paper)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NloCsm_FullGrid)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NloCsm_Paper_PaperFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NloCsm_FullGrid_PaperFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatchUnit_Paper)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatchUnit_FullGrid)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatchUnit_Paper_PaperFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MatchUnit_FullGrid_PaperFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConventionalCsm_FineSteps)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ConventionalCsm_AsWritten)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoarseSearch_PooledGrid)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HessianDerivs_90Points)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Search_BranchAndBound)->Apply(window_sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Search_BruteForcePooled)->Apply(window_sizes)->Unit(benchmark::kMicrosecond);
// The full-resolution brute force takes seconds per search past 1 m with all angles.
BENCHMARK(BM_Search_BruteForceFullResolution)->Apply(window_sizes)->Unit(benchmark::kMillisecond)
    ->MinTime(0.05);
BENCHMARK_MAIN();
