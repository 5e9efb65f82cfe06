#include "nlocsm/localization/localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/localization/see_through.hpp"
#include "nlocsm/slam/match_covariance.hpp"
#include "nlocsm/slam/motion_model.hpp"

namespace nlocsm::localization {
namespace {

using Clock = std::chrono::steady_clock;

double elapsed_us(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

std::uint8_t wall_cell(const TrackingConfig& t) {
  return static_cast<std::uint8_t>(
      std::clamp(std::ceil(t.wall_probability * ProbabilityGrid::kCellScale), 1.0, 255.0));
}

const LocalizerConfig& validated(const LocalizerConfig& c) {
  if (auto err = validate(c)) throw std::invalid_argument("localizer config: " + *err);
  return c;
}

// The checks that need the map and the config together, before the matcher is built from it.
ProbabilityGrid checked(ProbabilityGrid map, const LocalizerConfig& c) {
  if (map.empty()) throw std::invalid_argument("localizer: the map is empty");
  const std::uint8_t wall = wall_cell(validated(c).tracking);
  const auto cells = map.raw_cells();
  if (std::none_of(cells.begin(), cells.end(), [wall](std::uint8_t v) { return v >= wall; })) {
    throw std::invalid_argument(
        "localizer: the map has no occupied cell (none reaches "
        "tracking.wall_probability " +
        std::to_string(c.tracking.wall_probability) + ")");
  }
  return map;
}

// The slam front end's window rule with the localizer's numbers; no search penalty, since the
// map covers the whole place and does not pull scans back to where it was built.
slam::WindowConfig window_rule(const TrackingConfig& t) {
  slam::WindowConfig w;
  w.linear_base_m = t.linear_base_m;
  w.linear_per_m = t.linear_per_m;
  w.linear_per_rad = t.linear_per_rad;
  w.linear_max_m = t.linear_max_m;
  w.angular_base_rad = t.angular_base_rad;
  w.angular_per_rad = t.angular_per_rad;
  w.angular_per_m = t.angular_per_m;
  w.angular_max_rad = t.angular_max_rad;
  w.angular_step_rad = t.angular_step_rad;
  w.no_odometry_factor = t.no_odometry_factor;
  w.max_odometry_step_m = t.max_odometry_step_m;
  w.prior_residual_sigma = t.prior_residual_sigma;
  w.odometry_translation_sigma_m = t.odometry_translation_sigma_m;
  w.odometry_translation_sigma_per_m = t.odometry_translation_sigma_per_m;
  w.odometry_rotation_sigma_rad = t.odometry_rotation_sigma_rad;
  w.odometry_rotation_sigma_per_rad = t.odometry_rotation_sigma_per_rad;
  w.translation_penalty = 0.0;
  w.rotation_penalty = 0.0;
  return w;
}

// Two poses within `radius_m` and `angle_rad` of each other are one place.
bool same_place(const Pose2D& a, const Pose2D& b, double radius_m, double angle_rad) {
  return std::hypot(a.x - b.x, a.y - b.y) < radius_m &&
         std::abs(normalize_angle(a.theta - b.theta)) < angle_rad;
}

bool usable(const MatchResult& m) {
  return m.status == MatchStatus::kOk || m.status == MatchStatus::kDegenerate;
}

}  // namespace

std::string_view to_string(MatchVerdict verdict) {
  switch (verdict) {
    case MatchVerdict::kAccepted:
      return "accepted";
    case MatchVerdict::kNoPoints:
      return "no_points";
    case MatchVerdict::kMatchFailed:
      return "match_failed";
    case MatchVerdict::kLowScore:
      return "low_score";
    case MatchVerdict::kSeeThrough:
      return "see_through";
    case MatchVerdict::kScoreCollapse:
      return "score_collapse";
    case MatchVerdict::kOutOfWindow:
      return "out_of_window";
    case MatchVerdict::kLargeCorrection:
      return "large_correction";
    case MatchVerdict::kLooseFit:
      return "loose_fit";
    case MatchVerdict::kNotMatched:
      return "not_matched";
  }
  return "unknown";
}

Localizer::Localizer(ProbabilityGrid map, const LocalizerConfig& config, const Pose2D& laser_mount)
    : config_(validated(config)),
      laser_mount_(laser_mount),
      matcher_(checked(std::move(map), config), config.match),
      window_(window_rule(config.tracking)),
      wall_cell_(wall_cell(config.tracking)) {
  if (!laser_mount.is_finite() || std::hypot(laser_mount.x, laser_mount.y) > 100.0) {
    throw std::invalid_argument("localizer: the laser mount must be finite and within 100 m");
  }
  const ProbabilityGrid& grid = matcher_.grid();
  if (grid.resolution() * config_.global.level_factor > 10.0) {
    throw std::invalid_argument(
        "localizer: the global search's cells (resolution x global.level_factor) exceed 10 m");
  }
  GridLevel level(grid, config_.global.level_factor);
  level.sharpen(config_.match.cell_exponent);
  global_bounds_ = BoundPyramid(level);
  const double res = grid.resolution();
  const double half_w = 0.5 * grid.width() * res, half_h = 0.5 * grid.height() * res;
  map_center_ = Pose2D{grid.origin().x() + half_w, grid.origin().y() + half_h, 0.0};
  map_half_extent_m_ = std::max(half_w, half_h) + level.cell_size();
}

void Localizer::set_pose(const Pose2D& pose) {
  if (!usable_pose(pose)) {
    throw std::invalid_argument("localizer: set_pose needs a finite pose within 1e6 m");
  }
  confirmed_ = true;
  pose_ = pose.normalized();
  rejections_ = 0;
  recent_score_ = 0.0;
  hypotheses_.clear();
  fresh_pose_ = true;
}

void Localizer::relocalise() {
  confirmed_ = false;
  lost_pose_.reset();  // a pose forgotten on purpose is no guide either
  rejections_ = 0;
  recent_score_ = 0.0;
  hypotheses_.clear();
  scans_since_search_ = 0;
}

double Localizer::see_through(const Pose2D& robot) const {
  return count_see_through(matcher_.grid(), robot * laser_mount_, sensor_points_, wall_cell_,
                           config_.tracking.see_through_margin_m)
      .fraction();
}

Localizer::Check Localizer::test(const MatchResult& m) const {
  Check c;
  if (!usable(m)) {
    c.verdict = MatchVerdict::kMatchFailed;
    return c;
  }
  c.pose = m.pose;
  c.score = m.score;
  c.hessian = m.hessian;
  c.see_through = see_through(m.pose);
  if (m.score < config_.tracking.min_score) {
    c.verdict = MatchVerdict::kLowScore;
  } else if (c.see_through > config_.tracking.max_see_through) {
    c.verdict = MatchVerdict::kSeeThrough;
  } else {
    c.verdict = MatchVerdict::kAccepted;
  }
  return c;
}

Localizer::Check Localizer::match_from(const slam::Prediction& pred) {
  const TrackingConfig& t = config_.tracking;
  matcher_.set_window(pred.window);
  matcher_.set_prior(slam::prediction_prior(pred, window_));
  MatchResult m = matcher_.match(robot_points_, pred.pose);
  if (usable(m)) {
    // Gauss-Newton from the prediction itself too: the better fit wins (the pooled search picks
    // a translation only to its coarse cells).
    matcher_.set_window(SearchWindow{0.0, 0.0, pred.window.angular_step_rad});
    MatchResult alt = matcher_.match(robot_points_, pred.pose);
    if (usable(alt) && alt.score > m.score) m = std::move(alt);
  }
  Check c = test(m);
  if (c.verdict == MatchVerdict::kAccepted) {
    const double dx = std::abs(c.pose.x - pred.pose.x), dy = std::abs(c.pose.y - pred.pose.y);
    const double lim = pred.window.linear_window_m + t.window_margin_m;
    if (dx > lim || dy > lim ||
        std::abs(normalize_angle(c.pose.theta - pred.pose.theta)) >
            pred.window.angular_window_rad + t.window_margin_rad) {
      c.verdict = MatchVerdict::kOutOfWindow;
    } else if (std::hypot(c.pose.x - pred.pose.x, c.pose.y - pred.pose.y) > t.max_correction_m) {
      c.verdict = MatchVerdict::kLargeCorrection;
    }
  }
  return c;
}

std::vector<Localizer::Hypothesis> Localizer::global_candidates() {
  const GlobalConfig& g = config_.global;
  prepare_scan(robot_points_, config_.match.max_point_range_m, g.max_points, global_prep_);
  global_points_.assign(global_prep_.points);
  std::vector<Hypothesis> out;
  if (global_points_.size() < 3) return out;
  const SearchWindow window{map_half_extent_m_, std::acos(-1.0), g.angular_step_rad};
  const double full = 255.0 * static_cast<double>(global_points_.size());
  std::uint64_t wanted = static_cast<std::uint64_t>(std::ceil(g.min_search_score * full));
  wanted = std::max<std::uint64_t>(wanted, 1);
  // Twice the places it keeps: those past them are only rivals (a row of identical rooms holds
  // more places than are kept, the true one perhaps not among them).
  const auto keep = static_cast<std::size_t>(g.max_hypotheses);
  found_ = global_search_.search_distinct(global_bounds_, global_points_, map_center_, window,
                                          wanted, g.hypothesis_ratio, 2 * keep, g.separation_m,
                                          g.separation_rad);
  // Each found pose refined on the full grid, in one searched cell around it.
  const double cell = global_bounds_.finest().cell_size();
  for (std::size_t k = 0; k < found_.size(); ++k) {
    const CorrelativeSearchResult& found = found_[k];
    matcher_.set_prior(std::nullopt);
    matcher_.set_window(SearchWindow{cell, g.angular_step_rad, config_.tracking.angular_step_rad});
    const MatchResult m = matcher_.match(robot_points_, found.pose);
    const Check c = test(m);
    if (c.verdict != MatchVerdict::kAccepted) continue;
    // Two found poses that refine to one place are one hypothesis.
    const bool twin = std::any_of(out.begin(), out.end(), [&](const Hypothesis& h) {
      return same_place(h.pose, c.pose, cell, g.angular_step_rad);
    });
    if (twin) continue;
    Hypothesis h;
    h.pose = c.pose;
    h.accepted = 1;
    h.score_sum = h.last_score = c.score;
    h.see_through = h.see_through_sum = c.see_through;
    h.hessian = c.hessian;
    h.add_fit(c.score, c.see_through);
    h.shadow = k >= keep;
    out.push_back(h);
  }
  return out;
}

bool usable_pose(const Pose2D& p) {
  return p.is_finite() && std::abs(p.x) <= 1e6 && std::abs(p.y) <= 1e6;
}

bool is_loose_fit(const Eigen::Matrix3d& cov, const TrackingConfig& t) {
  const double half_trace = 0.5 * (cov(0, 0) + cov(1, 1));
  const double half_gap = 0.5 * (cov(0, 0) - cov(1, 1));
  const double widest = half_trace + std::sqrt(half_gap * half_gap + cov(0, 1) * cov(0, 1));
  return !(std::sqrt(widest) <= t.max_translation_sigma_m) ||
         !(std::sqrt(cov(2, 2)) <= t.max_rotation_sigma_rad);
}

LocalizerUpdate Localizer::add_scan(const LocalizerScan& scan) {
  const auto t0 = Clock::now();
  LocalizerUpdate u;
  u.index = stats_.scans++;
  if (std::isfinite(scan.stamp)) {
    if (have_stamp_ && scan.stamp < last_stamp_) {
      u.stamp_backwards = true;
      ++stats_.stamps_backwards;
    }
    have_stamp_ = true;
    last_stamp_ = scan.stamp;
  }
  // Finite returns within the range limits, in the robot frame for the matcher and in the
  // sensor frame for the beams.
  robot_points_.clear();
  sensor_points_.clear();
  const double lo = config_.range.min_range_m, hi = config_.range.max_range_m;
  for (const Eigen::Vector2d& p : scan.points) {
    const double range = p.norm();  // NaN for a non-finite point
    if (range >= lo && range <= hi) {
      robot_points_.push_back(laser_mount_.transform(p));
      sensor_points_.push_back(p);
    }
  }
  // The odometry's increment since the last scan that had it.
  std::optional<Pose2D> increment;
  const bool odometry_usable = scan.odometry && usable_pose(*scan.odometry);
  if (odometry_usable) {
    if (last_odometry_) increment = (last_odometry_->inverse() * *scan.odometry).normalized();
    last_odometry_ = *scan.odometry;
  } else if (scan.odometry) {
    // Not finite or beyond 1e6 m: predict() refuses it (an increment of NaN) and it is counted.
    increment = Pose2D{std::nan(""), std::nan(""), std::nan("")};
  }
  const bool empty = robot_points_.empty();
  if (empty) ++stats_.no_points;

  const Pose2D before = pose_;
  const slam::Prediction pred = slam::predict(pose_, increment, last_motion_, window_);
  if (pred.odometry_rejected) {
    u.odometry_rejected = true;
    ++stats_.odometry_rejected;
  }
  slam::Prediction first = pred;
  if (fresh_pose_ && !pred.odometry_used) {
    // A pose just given has no odometry behind it: the wider window.
    first.window.linear_window_m =
        std::min(window_.linear_max_m, window_.no_odometry_factor * window_.linear_base_m);
    first.window.angular_window_rad =
        std::min(window_.angular_max_rad, window_.no_odometry_factor * window_.angular_base_rad);
  } else if (confirmed_ && rejections_ > 0) {
    // The scan before was not matched: its odometry error is still in the prediction.
    first.window.linear_window_m =
        std::min(window_.linear_max_m, window_.no_odometry_factor * first.window.linear_window_m);
    first.window.angular_window_rad = std::min(
        window_.angular_max_rad, window_.no_odometry_factor * first.window.angular_window_rad);
  }
  fresh_pose_ = false;
  pose_ = u.predicted = pred.pose;
  const bool was_confirmed = confirmed_;
  if (confirmed_) {
    track(first, empty, u);
  } else {
    relocalise_step(pred, empty, u);
  }
  // The motion a scan without odometry is predicted by: the tracked one, not a jump between
  // hypotheses or to a fix.
  last_motion_ =
      was_confirmed && confirmed_ ? (before.inverse() * pose_).normalized() : pred.increment;
  if (odometry_usable) u.map_to_odom = (pose_ * scan.odometry->inverse()).normalized();
  u.pose = pose_;
  ++stats_.states[static_cast<int>(u.state)];
  u.time_us = elapsed_us(t0);
  return u;
}

void Localizer::track(const slam::Prediction& pred, bool empty, LocalizerUpdate& u) {
  u.hypotheses = 1;
  if (empty) {
    // Nothing seen: carried on by the odometry, not evidence of being lost.
    u.verdict = MatchVerdict::kNoPoints;
    u.state = LocalizationState::kUncertain;
    u.covariance = slam::unobserved_covariance(config_.covariance);
    return;
  }
  Check c = match_from(pred);
  const TrackingConfig& t = config_.tracking;
  if (c.verdict == MatchVerdict::kAccepted && recent_score_ > 0.0 &&
      c.score < t.collapse_ratio * recent_score_) {
    c.verdict = MatchVerdict::kScoreCollapse;
  }
  u.verdict = c.verdict;
  u.score = c.score;
  u.see_through = c.see_through;
  if (c.verdict == MatchVerdict::kAccepted) {
    const Eigen::Matrix3d cov = slam::match_covariance(c.hessian, config_.covariance);
    if (is_loose_fit(cov, config_.tracking)) {
      // The best pose there is, but not one to vouch for: neither a confirmation nor a strike.
      // (Weighing it against the prediction, a Kalman update with the odometry's per-scan error,
      // let the pose follow the odometry through a run of loose fits and lose it on intel-raw.)
      pose_ = c.pose;
      u.verdict = MatchVerdict::kLooseFit;
      u.state = LocalizationState::kUncertain;
      u.covariance = cov;
      return;
    }
    pose_ = c.pose;
    rejections_ = 0;
    recent_score_ = recent_score_ > 0.0 ? 0.8 * recent_score_ + 0.2 * c.score : c.score;
    u.state = LocalizationState::kTracking;
    u.covariance = cov;
    return;
  }
  u.covariance = slam::unobserved_covariance(config_.covariance);
  if (++rejections_ < t.max_rejections) {
    u.state = LocalizationState::kUncertain;
    return;
  }
  // Given up: the map-wide search starts at once, from this scan; the odometry carries the lost
  // pose on meanwhile.
  u.state = LocalizationState::kLost;
  ++stats_.lost_events;
  const Pose2D lost_at = pose_;
  relocalise();
  lost_pose_ = lost_at;
  run_global_search(u);
  u.hypotheses = static_cast<int>(hypotheses_.size());
}

void Localizer::run_global_search(LocalizerUpdate& u) {
  const auto t0 = Clock::now();
  std::vector<Hypothesis> found = global_candidates();
  u.global_search = true;
  u.global_search_ms = elapsed_us(t0) * 1e-3;
  ++stats_.global_searches;
  scans_since_search_ = 0;
  const GlobalConfig& g = config_.global;
  // A place already followed keeps its history; a new one joins.
  for (const Hypothesis& h : found) {
    const auto known =
        std::find_if(hypotheses_.begin(), hypotheses_.end(), [&](const Hypothesis& k) {
          return same_place(k.pose, h.pose, g.separation_m, g.separation_rad);
        });
    if (known == hypotheses_.end()) {
      hypotheses_.push_back(h);
    } else if (!h.shadow) {
      known->shadow = false;  // found among the kept places now: it may lead
    }
  }
}

void Localizer::relocalise_step(const slam::Prediction& pred, bool empty, LocalizerUpdate& u) {
  const GlobalConfig& g = config_.global;
  const Pose2D& increment = pred.increment;
  // Without odometry the hypotheses get the wider window and weaker prior too.
  const std::optional<Pose2D> odometry =
      pred.odometry_used ? std::optional<Pose2D>(increment) : std::nullopt;
  if (lost_pose_) lost_pose_ = (*lost_pose_ * increment).normalized();
  ++scans_since_search_;
  if (!empty) {
    // Every hypothesis moved by the odometry and matched there; those the scan refutes go.
    std::vector<Hypothesis> kept;
    for (Hypothesis& h : hypotheses_) {
      const slam::Prediction p = slam::predict(h.pose, odometry, increment, window_);
      const Check c = match_from(p);
      if (c.verdict != MatchVerdict::kAccepted) continue;
      h.pose = c.pose;
      ++h.accepted;
      h.score_sum += c.score;
      h.last_score = c.score;
      h.see_through = c.see_through;
      h.see_through_sum += c.see_through;
      h.add_fit(c.score, c.see_through);
      h.hessian = c.hessian;
      kept.push_back(h);
    }
    hypotheses_ = std::move(kept);
    if (hypotheses_.empty() || scans_since_search_ >= g.search_every_scans) run_global_search(u);
  } else {
    for (Hypothesis& h : hypotheses_) h.pose = (h.pose * increment).normalized();
    u.verdict = MatchVerdict::kNoPoints;
  }
  // The longest kept first, then the better fitting, the shadows (places the search found past
  // the ones it keeps) after all others. (Keeping the best fitting first let wrong places in: 4
  // scans of intel on aces' map were then reported tracking.)
  std::stable_sort(hypotheses_.begin(), hypotheses_.end(),
                   [](const Hypothesis& a, const Hypothesis& b) {
                     if (a.shadow != b.shadow) return b.shadow;
                     if (a.accepted != b.accepted) return a.accepted > b.accepted;
                     return a.mean() > b.mean();
                   });
  u.covariance = slam::unobserved_covariance(config_.covariance);
  if (hypotheses_.empty()) {
    if (u.verdict != MatchVerdict::kNoPoints) u.verdict = MatchVerdict::kNotMatched;
    u.state = LocalizationState::kLost;
    return;
  }
  // Up to max_hypotheses of each kind; a shadow leads only when no other is left.
  const auto keep = static_cast<std::size_t>(g.max_hypotheses);
  const auto shadows = static_cast<std::size_t>(std::count_if(
      hypotheses_.begin(), hypotheses_.end(), [](const Hypothesis& h) { return h.shadow; }));
  const std::size_t leading = hypotheses_.size() - shadows;
  if (leading > keep) {
    hypotheses_.erase(hypotheses_.begin() + static_cast<std::ptrdiff_t>(keep),
                      hypotheses_.begin() + static_cast<std::ptrdiff_t>(leading));
  }
  if (hypotheses_.size() > 2 * keep) hypotheses_.resize(2 * keep);
  hypotheses_.front().shadow = false;
  // A rival: any other place, shadows too (a row of identical rooms holds more places than are
  // kept, the true one perhaps not among them), that fits the last scans about as well.
  const Hypothesis& first = hypotheses_.front();
  const bool rival =
      std::any_of(hypotheses_.begin() + 1, hypotheses_.end(), [&](const Hypothesis& h) {
        // (A shadow found by this scan's search alone is no rival yet: one scan fits many
        // places, and at the sensor's rate a new search runs at every scan.)
        return h.recent_fit >= g.ambiguity_ratio * first.recent_fit &&
               (!h.shadow || h.accepted >= 2);
      });
  u.hypotheses = static_cast<int>(hypotheses_.size());
  const Hypothesis& lead = hypotheses_.front();
  // The pose reported meanwhile: after a loss, a hypothesis near where the odometry carried the
  // lost pose (a brief loss is more common than a kidnapping); else the one that fits the last
  // scans best. (The dead reckoning alone drifted metres off on intel-raw; the longest kept was
  // a place turned by pi there for 7 scans.)
  const auto continuing =
      lost_pose_
          ? std::find_if(hypotheses_.begin(), hypotheses_.end(),
                         [&](const Hypothesis& h) {
                           return same_place(h.pose, *lost_pose_, g.separation_m, g.separation_rad);
                         })
          : hypotheses_.end();
  const auto best_fit = std::max_element(
      hypotheses_.begin(), hypotheses_.end(),
      [](const Hypothesis& a, const Hypothesis& b) { return a.recent_fit < b.recent_fit; });
  const Hypothesis& shown = continuing != hypotheses_.end() ? *continuing : *best_fit;
  pose_ = shown.pose;
  u.score = shown.last_score;
  u.see_through = shown.see_through;
  if (u.verdict != MatchVerdict::kNoPoints) u.verdict = MatchVerdict::kAccepted;
  if (lead.accepted >= g.confirm_scans && !rival && !empty && lead.mean() >= g.confirm_min_score &&
      lead.mean_see_through() <= g.confirm_max_see_through &&
      !is_loose_fit(slam::match_covariance(lead.hessian, config_.covariance), config_.tracking)) {
    confirmed_ = true;
    pose_ = lead.pose;
    rejections_ = 0;
    recent_score_ = lead.mean();
    u.state = LocalizationState::kTracking;
    u.covariance = slam::match_covariance(lead.hessian, config_.covariance);
    ++stats_.relocalised_events;
    hypotheses_.clear();
    return;
  }
  u.state = lead.accepted >= 2 ? LocalizationState::kUncertain : LocalizationState::kRelocalising;
}

}  // namespace nlocsm::localization
