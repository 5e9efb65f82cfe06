#pragma once
// Target "scan_matcher": ScanMatcher::match with every part taken from the bytes: a profile,
// the algorithm and search method, any field of MatchConfig, a small grid, an initial pose and
// points (NaN, inf and huge ones included). A config validate() refuses is skipped; one it
// accepts must build the matcher, and every match must keep the promises of scan_matcher.hpp:
// no exception, finite pose and scores, theta in (-pi, pi], a message when the status is not ok.
// Branch and bound must find exactly the brute force's pose (branch_and_bound_search.hpp).
//
// Layout (see make_corpus.py): a header byte, the config overrides, the grid, the initial pose,
// the points, optionally a second window. Values are FuzzInput::real()'s tagged ones.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::fuzz {

/// Before each field a byte: odd takes a value from the input, even keeps the profile's.
inline void read_config_overrides(FuzzInput& in, MatchConfig& c) {
  auto real = [&](double& field) {
    if (in.flag()) field = in.real();
  };
  auto integer = [&](int& field) {
    if (in.flag()) field = in.integer();
  };
  auto boolean = [&](bool& field) {
    const std::uint8_t b = in.byte();
    if ((b & 1u) != 0) field = (b & 2u) != 0;
  };
  real(c.window.linear_window_m);
  real(c.window.angular_window_rad);
  real(c.window.angular_step_rad);
  real(c.window.translation_penalty);
  real(c.window.rotation_penalty);
  integer(c.pool_factor);
  real(c.cell_exponent);
  if (in.flag()) c.max_points = in.size();
  real(c.max_point_range_m);
  RefinerConfig& r = c.refiner;
  boolean(r.coarse_to_fine);
  boolean(r.step_control);
  integer(r.max_iterations);
  real(r.convergence_cell_fraction);
  real(r.pooled_convergence_cell_fraction);
  real(r.max_step_cells);
  boolean(r.pseudo_inverse);
  real(r.degeneracy_ratio);
  if (in.flag())
    r.gradient = in.flag() ? GradientFormula::kPaperLiteral : GradientFormula::kCorrected;
  boolean(r.pooled_residual_to_map_peak);
  real(r.coarse_prior_translation_weight);
  real(r.coarse_prior_rotation_weight);
}

inline SearchWindow read_window(FuzzInput& in) {
  SearchWindow w;
  w.linear_window_m = in.real();
  w.angular_window_rad = in.real();
  w.angular_step_rad = in.real();
  w.translation_penalty = in.real();
  w.rotation_penalty = in.real();
  return w;
}

/// Up to 128 x 128 cells (a larger grid costs the constructor's pyramid time, not new paths).
/// Cells from the input (mode 0), a room with walls that the fuzzer
/// reaches without spelling out cells (1), or one value (2). A resolution or origin no grid
/// takes is replaced: the grid is the matcher's input, not the reader's.
inline ProbabilityGrid read_grid(FuzzInput& in) {
  const int width = 1 + (in.byte() & 127);
  const int height = 1 + (in.byte() & 127);
  const double resolution = in.real();
  Eigen::Vector2d origin;
  origin.x() = in.real();  // one statement each: the order of reads is fixed
  origin.y() = in.real();
  if (!origin.allFinite()) origin.setZero();
  const int mode = in.choice(3);
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(width) * height);
  const std::uint8_t fill = in.byte();
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      std::uint8_t& cell = cells[static_cast<std::size_t>(j) * width + i];
      if (mode == 0) {
        cell = in.byte();
      } else if (mode == 1) {
        const bool wall = i == 0 || j == 0 || i == width - 1 || j == height - 1 ||
                          (i == width / 3 && j < height / 2) ||
                          (j == 2 * height / 3 && i > width / 2);
        cell = wall ? 230 : 25;
      } else {
        cell = fill;
      }
    }
  }
  try {
    return ProbabilityGrid(resolution, origin, width, height, cells);
  } catch (const std::invalid_argument&) {  // a resolution out of the grid's range
    return ProbabilityGrid(0.05, origin, width, height, std::move(cells));
  }
}

// Point-cell visits a match may cost. Larger windows take the same paths, only more often, and
// at 1e6 the target ran at ~350 exec/s under ASan; windows too wide for the matcher still run.
inline constexpr double kMatchWorkBudget = 2e5;

/// The promises of MatchResult for a scan of `raw_points` points under `config`.
inline void check_match(const MatchResult& r, std::size_t raw_points, const MatchConfig& config) {
  check(r.pose.is_finite() && normalized_angle(r.pose.theta),
        "match: pose not finite or theta not in (-pi, pi]");
  check(r.coarse_pose.is_finite() && normalized_angle(r.coarse_pose.theta),
        "match: coarse pose not finite or theta not in (-pi, pi]");
  check(std::isfinite(r.score) && r.score >= 0.0 && r.score <= 1.0 + 1e-6,
        "match: score not a mean probability");
  check(std::isfinite(r.coarse_score) && r.coarse_score >= 0.0 && r.coarse_score <= 1.0 + 1e-6,
        "match: coarse score not a mean probability");
  check(r.hessian.allFinite(), "match: non-finite Hessian");
  check(r.status == MatchStatus::kOk || !r.message.empty(), "match: a failure without a message");
  if (r.status == MatchStatus::kOk) check(r.rank == 3, "match: ok but rank below 3");
  check(r.points_used + r.points_dropped <= raw_points, "match: more points than the scan has");
  check(config.max_points == 0 || r.points_used <= config.max_points,
        "match: more points used than max_points");
  check(r.iterations >= 0 && r.evaluations >= r.iterations, "match: bad iteration counts");
}

/// The translation steps a side of the window on the level the search runs on.
inline int window_steps(const MatchConfig& c, double resolution) {
  const bool pooled =
      c.algorithm == Algorithm::kNloCsm && c.search != SearchMethod::kBranchAndBound;
  return search_half_steps(c.window.linear_window_m, resolution * (pooled ? c.pool_factor : 1));
}

/// A rough count of point-cell visits of a match, to skip inputs that would only be slow: a
/// window or iteration count that validate() accepts can still ask for minutes of work.
inline double match_work(const MatchConfig& c, double resolution, std::size_t points) {
  const double side = 2.0 * window_steps(c, resolution) + 1.0;
  const double angles =
      2.0 * search_half_steps(c.window.angular_window_rad, c.window.angular_step_rad) + 1.0;
  const double used =
      static_cast<double>(c.max_points == 0 ? points : std::min<std::size_t>(points, c.max_points));
  // Branch and bound: every top block's bound (blocks of 8 cells a side at the least, on a
  // grid of one cell), then 8 x 8 blocks near the map.
  const double search = c.search == SearchMethod::kBruteForce
                            ? side * side * angles * used
                            : angles * (used + 1.0) * (std::pow(side / 8.0 + 1.0, 2.0) + 4096.0);
  const double levels =
      c.algorithm == Algorithm::kNloCsm ? 1.0 + std::log2(static_cast<double>(c.pool_factor)) : 1.0;
  return search + levels * (c.refiner.max_iterations + 1.0) * used;
}

/// Runs `config` on the inputs unless it is too slow to fuzz; checks the result. A window wider
/// than kMaxWindowSteps always runs: the matcher must refuse it, not try.
inline std::optional<MatchResult> checked_match(ScanMatcher& matcher, const MatchConfig& config,
                                                const PointScan& scan, const Pose2D& initial) {
  const double resolution = matcher.grid().resolution();
  const bool too_wide = window_steps(config, resolution) > kMaxWindowSteps;
  if (!too_wide && match_work(config, resolution, scan.size()) > kMatchWorkBudget) {
    return std::nullopt;
  }
  MatchResult result;
  must_not_throw("ScanMatcher::match", [&] { result = matcher.match(scan, initial); });
  check_match(result, scan.size(), config);
  if (too_wide && initial.is_finite()) {
    check(result.status == MatchStatus::kInvalidInput,
          "match: a window wider than kMaxWindowSteps was not refused");
  }
  return result;
}

inline int fuzz_scan_matcher(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  const std::uint8_t header = in.byte();
  MatchConfig config = (header & 1u) != 0 ? paper_profile() : default_profile();
  config.algorithm = (header & 2u) != 0 ? Algorithm::kCsm : Algorithm::kNloCsm;
  constexpr SearchMethod kMethods[] = {SearchMethod::kBruteForce, SearchMethod::kBranchAndBound,
                                       SearchMethod::kBranchAndBoundOnSearchLevel,
                                       SearchMethod::kBruteForce};
  config.search = kMethods[(header >> 2) & 3u];
  const bool second_window = (header & 16u) != 0;
  read_config_overrides(in, config);
  const ProbabilityGrid grid = read_grid(in);
  const Pose2D initial{in.real(), in.real(), in.real()};
  const std::size_t count = std::min<std::size_t>(in.raw<std::uint16_t>(), 1024);
  PointScan scan;
  for (std::size_t k = 0; k < count && in.remaining() > 0; ++k) {
    const double x = in.real();
    scan.emplace_back(x, in.real());
  }
  const std::optional<SearchWindow> window2 =
      second_window ? std::optional<SearchWindow>(read_window(in)) : std::nullopt;

  if (validate(config)) return 0;  // refused: the matcher would throw, as documented

  std::optional<ScanMatcher> matcher;
  must_not_throw("the ScanMatcher constructor on a config validate() accepts",
                 [&] { matcher.emplace(grid, config); });
  const std::optional<MatchResult> result = checked_match(*matcher, config, scan, initial);

  // Branch and bound against the brute force it claims to equal, on the same level.
  if (result && config.search != SearchMethod::kBruteForce &&
      result->status != MatchStatus::kInvalidInput && result->status != MatchStatus::kNoPoints) {
    MatchConfig brute = config;
    brute.search = SearchMethod::kBruteForce;
    if (config.search == SearchMethod::kBranchAndBound) brute.algorithm = Algorithm::kCsm;
    ScanMatcher reference(grid, brute);
    if (const auto expected = checked_match(reference, brute, scan, initial)) {
      check((expected->status == MatchStatus::kOutOfMap) ==
                (result->status == MatchStatus::kOutOfMap),
            "branch and bound: out of map where the brute force is not, or the reverse");
      if (result->status != MatchStatus::kOutOfMap) {
        check(expected->coarse_pose.x == result->coarse_pose.x &&
                  expected->coarse_pose.y == result->coarse_pose.y &&
                  expected->coarse_pose.theta == result->coarse_pose.theta &&
                  expected->coarse_score == result->coarse_score,
              "branch and bound: a pose or score other than the brute force's");
      }
    }
  }

  if (window2) {
    MatchConfig changed = config;
    changed.window = *window2;
    if (validate(changed)) {
      bool refused = false;
      try {
        matcher->set_window(*window2);
      } catch (const std::invalid_argument&) {
        refused = true;
      }
      check(refused, "set_window took a window validate() refuses");
    } else {
      must_not_throw("set_window on a window validate() accepts",
                     [&] { matcher->set_window(*window2); });
      checked_match(*matcher, changed, scan, initial);
    }
  }
  return 0;
}

}  // namespace nlocsm::fuzz
