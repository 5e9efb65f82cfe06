#include "nlocsm/accel/fixed_point_engine.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "nlocsm/accel/fixed_point.hpp"
#include "nlocsm/accel/match_unit.hpp"
#include "nlocsm/accel/read_master.hpp"

namespace nlocsm::accel {
namespace {

std::uint32_t as_register(std::int64_t raw) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(raw));
}

// A window of a level's cells as the map memories hold them: c / 256, the host rescaling the
// grid's c / 255 (255 saturates at 255/256); cells outside the level are 0.
std::vector<std::uint8_t> memory_cells(const GridLevel& level, int x0, int y0, int w, int h) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const int c = level.at(x0 + i, y0 + j);
      bytes[static_cast<std::size_t>(j) * w + i] =
          static_cast<std::uint8_t>(std::min(255, (c * 256 + 127) / 255));
    }
  }
  return bytes;
}

// The start of a window of `size` cells of a level `total` cells long, centred near cell c,
// inside the level where it fits, rounded down to a multiple of `align`.
int window_start(double c, int size, int total, int align = 1) {
  const double start = std::clamp(c - size / 2.0, 0.0, std::max(0.0, double(total - size)));
  return static_cast<int>(start) / align * align;
}

// Whether c lies in the middle half of the window from `start`: a resident window is kept
// while the pose stays there (one upload per window, not per pose).
bool in_middle_half(double c, int start, int size) {
  return std::abs(c - (start + size / 2.0)) <= size / 4.0;
}

// A pose coordinate in cells of a level (0 for a non-finite one).
double cells_of(double v, double origin, double inv_cell) {
  return std::isfinite(v) ? (v - origin) * inv_cell : 0.0;
}

}  // namespace

AcceleratorDriver::AcceleratorDriver(AcceleratorBus& bus, const AcceleratorConfig& config)
    : bus_(bus), config_(validated(config)) {
  validate(config_.match_unit, config_);
  check_build();
}

void AcceleratorDriver::check_build() {
  // Once, at start (not counted in the ledger): the build must be the one configured.
  const std::uint32_t id = bus_.read_register(reg::kId);
  const std::uint32_t version = bus_.read_register(reg::kVersion);
  std::array<std::uint32_t, 7> read{};
  for (std::size_t k = 0; k < read.size(); ++k) {
    read[k] = bus_.read_register(reg::kParam0 + 4 * static_cast<std::uint32_t>(k));
  }
  std::string diff = build_mismatch(config_, id, version, read);
  if (diff.empty() && config_.match_unit.enabled) {
    // The match unit's lanes, banks and widths.
    const MatchUnitConfig& m = config_.match_unit;
    const std::uint32_t p4 = bus_.read_register(reg::kParam4);
    const std::uint32_t p5 = bus_.read_register(reg::kParam5);
    const std::uint32_t pool = bus_.read_register(reg::kPoolBytes);
    const int want[4] = {m.search_lanes, m.search_banks, m.fine_lanes, m.solve_entry_bits};
    const char* names[4] = {"SEARCH_LANES", "SEARCH_BANKS", "FINE_LANES", "SOLVE_ENTRY_BITS"};
    auto add = [&diff](const std::string& name, std::uint32_t have, std::uint32_t wanted) {
      diff += (diff.empty() ? "" : "; ") + name + ": the hardware has " + std::to_string(have) +
              ", the driver's configuration " + std::to_string(wanted);
    };
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t have = (p4 >> (8 * k)) & 0xFFu;
      if (have != static_cast<std::uint32_t>(want[k])) add(names[k], have, want[k]);
    }
    if (p5 != static_cast<std::uint32_t>(m.solve_rhs_bits)) add("SOLVE_RHS_BITS", p5, m.solve_rhs_bits);
    if (pool != m.pooled_bytes) add("POOL_BYTES", pool, m.pooled_bytes);
  }
  if (!diff.empty()) {
    throw std::runtime_error(
        "accelerator driver: the accelerator is not the build it is configured for: " + diff);
  }
}

std::uint64_t AcceleratorDriver::transfer(StreamChannel channel,
                                          std::span<const std::uint8_t> bytes) {
  if (!config_.fetch.read_master || !config_.fetch.driver_fetches) {
    return bus_.stream(channel, bytes);
  }
  // The read master: the bytes go to a buffer in system memory, the accelerator fetches them.
  const std::uint64_t address =
      channel == StreamChannel::kMap ? config_.fetch.map_buffer : config_.fetch.scan_buffer;
  bus_.write_system_memory(address, bytes);
  write(reg::addr_lo(channel), static_cast<std::uint32_t>(address));
  write(reg::addr_hi(channel), static_cast<std::uint32_t>(address >> 32));
  write(reg::length(channel), static_cast<std::uint32_t>(bytes.size()));
  write(reg::kFetch, reg::fetch_bit(channel));
  const std::uint32_t status =
      acknowledge(reg::kStatusFetchDone | reg::kStatusFetchError | reg::kStatusError);
  if (status & (reg::kStatusError | reg::kStatusFetchError)) {
    throw std::runtime_error(
        std::string("accelerator refused or failed a fetch (STATUS ") + std::to_string(status) +
        "): " + ((status & reg::kStatusFetchError) ? "the memory answered an error" : "refused"));
  }
  return estimated_fetch_cycles(config_, bytes.size());
}

std::uint32_t AcceleratorDriver::acknowledge(std::uint32_t clear) {
  bus_.wait_for_interrupt();
  ledger_.bus_cycles += config_.timing.interrupt_cycles;
  // The handler reads why the interrupt came, then clears it.
  const std::uint32_t status = bus_.read_register(reg::kStatus);
  ledger_.bus_cycles += config_.timing.bus_access_cycles;
  write(reg::kStatus, clear);
  return status;
}

void AcceleratorDriver::write(std::uint32_t address, std::uint32_t value) {
  bus_.write_register(address, value);
  ledger_.bus_cycles += config_.timing.bus_access_cycles;
  // Every write is what the register holds now, for write_cached.
  const std::size_t k = address / 4 % kRegisterWords;
  written_[k] = value;
  written_valid_.set(k);
}

std::uint32_t AcceleratorDriver::read32(std::uint32_t address) {
  ledger_.bus_cycles += config_.timing.bus_access_cycles;
  return bus_.read_register(address);
}

std::pair<int, int> AcceleratorDriver::read_best_offset() {
  const std::uint32_t offset = read32(reg::kBestOffset);
  return {static_cast<std::int16_t>(offset & 0xFFFFu), static_cast<std::int16_t>(offset >> 16)};
}

void AcceleratorDriver::count_map_transfer(std::uint64_t cycles, std::size_t bytes) {
  ledger_.map_transfer_cycles += cycles;
  ++ledger_.map_transfers;
  ledger_.map_bytes += bytes;
}

std::uint64_t AcceleratorDriver::read64(std::uint32_t address) {
  const std::uint64_t lo = bus_.read_register(address);
  const std::uint64_t hi = bus_.read_register(address + 4);
  ledger_.bus_cycles += 2 * config_.timing.bus_access_cycles;
  return lo | (hi << 32);
}

void AcceleratorDriver::set_map(const GridLevel& level) {
  level_ = &level;
}

void AcceleratorDriver::upload_map_around(const Pose2D& pose) {
  const GridLevel& level = *level_;
  const std::uint64_t capacity = config_.memory.map_bytes;
  const bool whole = std::uint64_t(level.width()) * std::uint64_t(level.height()) <= capacity;
  int w = level.width(), h = level.height(), x0 = 0, y0 = 0;
  if (!whole) {
    // A window as square as the memory allows, centred on the pose's cell, inside the level.
    const int side = static_cast<int>(std::sqrt(static_cast<double>(capacity)));
    w = std::min(w, std::max(side, 1));
    h = std::min<int>(h, static_cast<int>(capacity / static_cast<std::uint64_t>(w)));
    const double ic = level.inv_cell_size();
    const double cx = cells_of(pose.x, level.origin().x(), ic);
    const double cy = cells_of(pose.y, level.origin().y(), ic);
    x0 = window_start(cx, w, level.width());
    y0 = window_start(cy, h, level.height());
    if (resident_level_ == &level && window_w_ == w && window_h_ == h) {
      const bool inside = in_middle_half(cx, window_x_, w) && in_middle_half(cy, window_y_, h);
      if (inside || (x0 == window_x_ && y0 == window_y_)) return;
    }
  } else if (resident_level_ == &level) {
    return;
  }
  // The match unit's map memory takes even rows only: a column of zeros (outside the level),
  // or one column less of a window.
  if (config_.match_unit.enabled && w % 2 != 0) {
    if (static_cast<std::uint64_t>(w + 1) * static_cast<std::uint64_t>(h) <= capacity) {
      ++w;
    } else {
      --w;
    }
  }
  pooled_fine_level_ = nullptr;  // the match unit's windows no longer line up
  const std::vector<std::uint8_t> bytes = memory_cells(level, x0, y0, w, h);
  write(reg::kMapRowLen, static_cast<std::uint32_t>(w));
  write(reg::kMapRows, static_cast<std::uint32_t>(h));
  count_map_transfer(transfer(StreamChannel::kMap, bytes), bytes.size());
  resident_level_ = &level;
  window_x_ = x0, window_y_ = y0, window_w_ = w, window_h_ = h;
}

void AcceleratorDriver::set_scan(const PointBuffer& points) {
  points_ = &points;
  resident_scan_ = nullptr;  // contents may have changed: upload before the next call
}

void AcceleratorDriver::upload_scan_if_needed() {
  const double cell = level_->cell_size();
  if (resident_scan_ == points_ && resident_scan_cell_ == cell &&
      resident_scan_size_ == points_->size()) {
    return;
  }
  // Points in cells of the resident map, coordinate format.
  const FixedFormat f = config_.datapath.coordinate();
  std::vector<std::uint8_t> bytes(points_->size() * 8);
  for (std::size_t k = 0; k < points_->size(); ++k) {
    const std::int32_t xy[2] = {static_cast<std::int32_t>(quantize(points_->x[k] / cell, f)),
                                static_cast<std::int32_t>(quantize(points_->y[k] / cell, f))};
    std::memcpy(bytes.data() + 8 * k, xy, 8);
  }
  write(reg::kPoints, static_cast<std::uint32_t>(points_->size()));
  ledger_.scan_transfer_cycles += transfer(StreamChannel::kScan, bytes);
  ++ledger_.scan_transfers;
  resident_scan_ = points_;
  resident_scan_cell_ = cell;
  resident_scan_size_ = points_->size();
}

void AcceleratorDriver::write_pose(const Pose2D& pose, double centre_offset) {
  write_pose_at(pose, centre_offset, window_x_, window_y_);
}

void AcceleratorDriver::write_pose_at(const Pose2D& pose, double centre_offset, int x0, int y0) {
  const FixedFormat f = config_.datapath.coordinate();
  const double ic = level_->inv_cell_size();
  write(reg::kPoseX,
        as_register(quantize((pose.x - level_->origin().x()) * ic - x0 - centre_offset, f)));
  write(reg::kPoseY,
        as_register(quantize((pose.y - level_->origin().y()) * ic - y0 - centre_offset, f)));
  const double theta = normalize_angle(std::isfinite(pose.theta) ? pose.theta : 0.0);
  write(reg::kPoseTheta,
        as_register(std::llround(std::ldexp(theta, config_.datapath.angle_bits()))));
}

std::uint64_t AcceleratorDriver::device_cycles() {
  // The model's own clock counter: instrumentation, not traffic the SoC would generate.
  return (static_cast<std::uint64_t>(bus_.read_register(reg::kCyclesHi)) << 32) |
         bus_.read_register(reg::kCyclesLo);
}

void AcceleratorDriver::start_and_wait(CallMode mode) {
  const std::uint64_t before = device_cycles();
  write(reg::kCtrl, reg::kCtrlStart | (static_cast<std::uint32_t>(mode) << 1));
  const std::uint32_t status = acknowledge(reg::kStatusDone | reg::kStatusError);
  // CYCLES stopped with the call (it counts busy clocks only).
  (mode == CallMode::kHessian ? ledger_.hessian_cycles
   : mode == CallMode::kMatch ? ledger_.match_cycles
                              : ledger_.score_cycles) += device_cycles() - before;
  if (status & reg::kStatusError) {
    // The driver keeps maps and scans within the memories, so this is a fault, not bad input.
    throw std::runtime_error(
        "accelerator refused a call (STATUS.error): a map or scan larger than its memory, or "
        "sizes that disagree with the memories");
  }
}

std::uint64_t AcceleratorDriver::score(const Pose2D& pose) {
  if (config_.match_unit.enabled) {
    const CorrelativeSearchResult r = unit_search(pose, 0, 0, 0.0);
    return r.raw_score;
  }
  upload_map_around(pose);
  upload_scan_if_needed();
  write_pose(pose, 0.0);  // coarse mode reads the cell containing the point
  start_and_wait(CallMode::kScore);
  ++ledger_.score_calls;
  ++ledger_.score_poses;
  return read64(reg::kScoreLo);
}

CorrelativeSearchResult AcceleratorDriver::search(const Pose2D& center, const SearchWindow& w) {
  const int n = search_half_steps(w.linear_window_m, level_->cell_size());
  // The search mode keeps one best per angle by raw score alone, so a penalised window runs
  // the host loop.
  const bool penalised = w.translation_penalty > 0.0 || w.rotation_penalty > 0.0;
  if (!config_.driver.hardware_search || n > kSearchStepsMax || penalised) {
    return MatchingEngine::search(center, w);
  }
  const int na = search_half_steps(w.angular_window_rad, w.angular_step_rad);
  if (config_.match_unit.enabled) {
    if (n > config_.match_unit.max_search_steps() || na > 255) {
      return MatchingEngine::search(center, w);
    }
    return unit_search(center, n, na, w.angular_step_rad);
  }
  upload_map_around(center);
  upload_scan_if_needed();
  write(reg::kSearchSteps, static_cast<std::uint32_t>(n));
  CorrelativeSearchResult best;
  best.pose = center;
  BestCandidate choice;
  // Angles in the host loop's order; within one, the accelerator applies the same rule with
  // q^2 + r^2, which orders its candidates as q^2 + r^2 + a^2 does.
  for (int a = -na; a <= na; ++a) {
    const double theta = normalize_angle(center.theta + a * w.angular_step_rad);
    write_pose({center.x, center.y, theta}, 0.0);
    start_and_wait(CallMode::kSearch);
    ++ledger_.score_calls;
    ledger_.score_poses += static_cast<std::uint64_t>(2 * n + 1) * (2 * n + 1);
    const std::uint64_t raw = read64(reg::kScoreLo);
    const auto [q, r] = read_best_offset();
    if (choice.offer(raw, static_cast<long>(q * q + r * r + a * a))) {
      const double cell = level_->cell_size();
      best.pose = {center.x + q * cell, center.y + r * cell, theta};
    }
  }
  best.raw_score = choice.raw;
  best.candidates = window_candidates(n, na);
  best.evaluated = best.candidates;
  return best;
}

HessianDerivs AcceleratorDriver::hessian_derivs_in_cells(const Pose2D& pose, float target) {
  upload_map_around(pose);
  upload_scan_if_needed();
  write_pose(pose, 0.5);  // fine mode interpolates between cell centres
  const DatapathConfig& d = config_.datapath;
  write(reg::kTarget, as_register(quantize(target, d.value())));
  start_and_wait(CallMode::kHessian);
  ++ledger_.hessian_calls;
  return read_results_in_cells();
}

HessianDerivs AcceleratorDriver::read_results_in_cells() {
  double v[10];
  const FixedFormat acc = config_.datapath.accumulator();
  for (int q = 0; q < 10; ++q) {
    v[q] = to_double(static_cast<std::int64_t>(read64(reg::kResults + 8 * q)), acc);
  }
  HessianDerivs hd;
  hd.H << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  hd.K << v[6], v[7], v[8];
  hd.cost = v[9];
  return hd;
}

HessianDerivs AcceleratorDriver::in_world_units(HessianDerivs hd) const {
  // Cells to metres: J_world = diag(1/cell, 1/cell, 1) J_cell.
  const double ic = level_->inv_cell_size();
  const Eigen::Vector3d d(ic, ic, 1.0);
  hd.H = d.asDiagonal() * hd.H * d.asDiagonal();
  hd.K = d.asDiagonal() * hd.K;
  // Each entry sums one rounded product per point, errors of about an LSB that add up like
  // a random walk: sqrt(n) LSB, in the world units of the x and y entries.
  const DatapathConfig& dp = config_.datapath;
  hd.h_noise = std::sqrt(static_cast<double>(points_->size())) *
               std::ldexp(1.0, -std::min(dp.jacobian_frac, dp.accumulator_frac)) * ic * ic;
  return hd;
}

HessianDerivs AcceleratorDriver::hessian_derivs(const Pose2D& pose, float target) {
  const HessianDerivs hd = in_world_units(hessian_derivs_in_cells(pose, target));
  ledger_.host_solve_cycles += config_.timing.host_solve_cycles;
  return hd;
}

void AcceleratorDriver::write_cached(std::uint32_t address, std::uint32_t value) {
  const std::size_t k = address / 4 % kRegisterWords;
  if (written_valid_.test(k) && written_[k] == value) return;
  write(address, value);
}

std::string AcceleratorDriver::whole_match_refusal(const MatchConfig& c,
                                                   const GridLevel& search_level,
                                                   const GridLevel& fine_level) const {
  const MatchUnitConfig& m = config_.match_unit;
  if (!m.enabled) return "this accelerator has no match unit";
  if (c.algorithm != Algorithm::kNloCsm) return "the match unit runs NLO-CSM only";
  if (c.search != SearchMethod::kBruteForce) return "the branch-and-bound search runs on the host";
  if (c.window.translation_penalty > 0.0 || c.window.rotation_penalty > 0.0) {
    return "the match unit's search has no penalty";
  }
  if (c.refiner.coarse_to_fine && search_level.factor() != fine_level.factor()) {
    return "the match unit runs Gauss-Newton on the full grid only (coarse_to_fine off)";
  }
  if (c.refiner.pseudo_inverse) return "the match unit's solve is a plain inverse (pseudo_inverse off)";
  if (c.refiner.gradient != GradientFormula::kCorrected) return "the corrected gradient only";
  if (fine_level.factor() != 1) return "Gauss-Newton on the full grid";
  const int f = search_level.factor();
  if (!std::has_single_bit(static_cast<unsigned>(f)) || f > 128) {
    return "the pool factor must be a power of two up to 128";
  }
  if (search_half_steps(c.window.linear_window_m, search_level.cell_size()) >
      m.max_search_steps()) {
    return "the linear window spans more than " + std::to_string(m.max_search_steps()) +
           " pooled cells on a side (search_banks " + std::to_string(m.search_banks) + ")";
  }
  if (search_half_steps(c.window.angular_window_rad, c.window.angular_step_rad) > 255) {
    return "more than 255 angle steps on a side";
  }
  if (c.refiner.max_iterations > 0xFFFF) return "more than 65535 iterations";
  return {};
}

void AcceleratorDriver::upload_match_maps(const Pose2D& pose, const GridLevel& pooled) {
  const GridLevel& fine = *level_;
  const int f = pooled.factor();
  auto round_up = [](int v, int m) { return (v + m - 1) / m * m; };
  // The full level: an even row, the origin on a pooled cell's corner.
  const std::uint64_t capacity = config_.memory.map_bytes;
  const int step = std::max(2, f);
  const int side = static_cast<int>(std::sqrt(static_cast<double>(capacity)));
  const int w = std::min(side / step * step, round_up(fine.width(), step));
  if (w < step) throw std::runtime_error("accelerator driver: the map memory is too small");
  const int h = std::min(static_cast<int>(capacity / static_cast<std::uint64_t>(w)),
                         round_up(fine.height(), 2));
  const double ic = fine.inv_cell_size();
  const double cx = cells_of(pose.x, fine.origin().x(), ic);
  const double cy = cells_of(pose.y, fine.origin().y(), ic);
  const int x0 = window_start(cx, w, fine.width(), f), y0 = window_start(cy, h, fine.height(), f);
  // Kept while the pose stays in its middle half, or where it would be placed again (a window
  // that holds the whole level).
  const bool fine_kept = resident_level_ == &fine && pooled_fine_level_ == &fine &&
                         window_w_ == w && window_h_ == h &&
                         ((in_middle_half(cx, window_x_, w) && in_middle_half(cy, window_y_, h)) ||
                          (x0 == window_x_ && y0 == window_y_));
  if (!fine_kept) {
    const std::vector<std::uint8_t> bytes = memory_cells(fine, x0, y0, w, h);
    write(reg::kMapRowLen, static_cast<std::uint32_t>(w));
    write(reg::kMapRows, static_cast<std::uint32_t>(h));
    count_map_transfer(transfer(StreamChannel::kMap, bytes), bytes.size());
    resident_level_ = &fine;
    window_x_ = x0, window_y_ = y0, window_w_ = w, window_h_ = h;
    pooled_fine_level_ = &fine;
  }
  // The pooled level: as much around the pose as its memory holds (more than the full window:
  // the search's far points still score).
  upload_pooled_around(pooled, cx / f, cy / f);
  write_cached(reg::kPoolX, as_register(window_x_ / f - pool_x_));
  write_cached(reg::kPoolY, as_register(window_y_ / f - pool_y_));
}

void AcceleratorDriver::upload_pooled_around(const GridLevel& level, double cx, double cy) {
  const std::uint64_t capacity = config_.match_unit.pooled_bytes;
  const int side = static_cast<int>(std::sqrt(static_cast<double>(capacity)));
  const int w = std::max(1, std::min(side, level.width()));
  const int h = std::min(static_cast<int>(capacity / static_cast<std::uint64_t>(w)), level.height());
  const int x0 = window_start(cx, w, level.width()), y0 = window_start(cy, h, level.height());
  const bool kept = pooled_level_ == &level && pool_w_ == w && pool_h_ == h &&
                    ((in_middle_half(cx, pool_x_, w) && in_middle_half(cy, pool_y_, h)) ||
                     (x0 == pool_x_ && y0 == pool_y_));
  if (kept) return;
  const std::vector<std::uint8_t> bytes = memory_cells(level, x0, y0, w, h);
  write_cached(reg::kPoolRowLen, static_cast<std::uint32_t>(w));
  write_cached(reg::kPoolRows, static_cast<std::uint32_t>(h));
  count_map_transfer(bus_.stream(StreamChannel::kPooledMap, bytes), bytes.size());
  pooled_level_ = &level;
  pool_x_ = x0, pool_y_ = y0, pool_w_ = w, pool_h_ = h;
}

CorrelativeSearchResult AcceleratorDriver::unit_search(const Pose2D& center, int n, int na,
                                                      double angular_step) {
  // The current level as the pooled map, as large a window around the pose as it holds.
  const GridLevel& level = *level_;
  const double ic = level.inv_cell_size();
  upload_pooled_around(level, cells_of(center.x, level.origin().x(), ic),
                       cells_of(center.y, level.origin().y(), ic));
  upload_scan_if_needed();
  const DatapathConfig& d = config_.datapath;
  // The pose relative to the pooled window; the unit adds half a cell (the coarse convention).
  write_pose_at(center, 0.5, pool_x_, pool_y_);
  write_cached(reg::kPoolShift, 0);
  write_cached(reg::kPoolX, 0);
  write_cached(reg::kPoolY, 0);
  write_cached(reg::kSearchSteps, static_cast<std::uint32_t>(n));
  write_cached(reg::kAngleSteps, static_cast<std::uint32_t>(na));
  write_cached(reg::kAngleStep,
               as_register(std::llround(std::ldexp(angular_step, d.angle_bits()))));
  write_cached(reg::kMatchFlags, reg::kMatchSearchOnly);
  const std::uint64_t before = device_cycles();
  write(reg::kCtrl, reg::kCtrlStart | reg::kCtrlModeMatch);
  const std::uint32_t status = acknowledge(reg::kStatusDone | reg::kStatusError);
  ledger_.score_cycles += device_cycles() - before;
  if (status & reg::kStatusError) {
    throw std::runtime_error("accelerator refused a search call (STATUS.error)");
  }
  ++ledger_.score_calls;
  ledger_.score_poses += window_candidates(n, na);
  CorrelativeSearchResult best;
  best.raw_score = read64(reg::kScoreLo);
  const auto [q, r] = read_best_offset();
  const int a = static_cast<std::int32_t>(read32(reg::kBestAngle));
  const double cell = level.cell_size();
  best.pose = {center.x + q * cell, center.y + r * cell,
               normalize_angle(center.theta + a * angular_step)};
  if (best.raw_score == 0) best.pose = center;
  best.candidates = window_candidates(n, na);
  best.evaluated = best.candidates;
  return best;
}

std::optional<WholeMatchResult> AcceleratorDriver::whole_match(const WholeMatchRequest& rq) {
  if (!config_.match_unit.enabled || !rq.config || !rq.search_level || !rq.fine_level) {
    return std::nullopt;
  }
  const MatchConfig& c = *rq.config;
  const GridLevel& pooled = *rq.search_level;
  if (!whole_match_refusal(c, pooled, *rq.fine_level).empty()) return std::nullopt;
  level_ = rq.fine_level;
  upload_match_maps(rq.start, pooled);
  upload_scan_if_needed();
  const DatapathConfig& d = config_.datapath;
  const FixedFormat cf = d.coordinate();
  const int n = search_half_steps(c.window.linear_window_m, pooled.cell_size());
  const int na = search_half_steps(c.window.angular_window_rad, c.window.angular_step_rad);
  const double cell = level_->cell_size();
  write_pose(rq.start, 0.5);
  write_cached(reg::kTarget, as_register(quantize(1.0, d.value())));
  write_cached(reg::kSearchSteps, static_cast<std::uint32_t>(n));
  write_cached(reg::kPoolShift, static_cast<std::uint32_t>(std::countr_zero(
                                    static_cast<unsigned>(pooled.factor()))));
  write_cached(reg::kAngleSteps, static_cast<std::uint32_t>(na));
  write_cached(reg::kAngleStep,
               as_register(std::llround(std::ldexp(c.window.angular_step_rad, d.angle_bits()))));
  write_cached(reg::kIterations, static_cast<std::uint32_t>(c.refiner.max_iterations));
  write_cached(reg::kMatchFlags, c.refiner.step_control ? reg::kMatchStepControl : 0u);
  write_cached(reg::kTolerance, as_register(quantize(c.refiner.convergence_cell_fraction, cf)));
  write_cached(reg::kMaxStep, as_register(quantize(c.refiner.max_step_cells, cf)));
  write_cached(reg::kLengthScale, as_register(quantize(rq.length_scale / cell, cf)));
  start_and_wait(CallMode::kMatch);
  ++ledger_.match_calls;
  WholeMatchResult out;
  out.coarse.raw_score = read64(reg::kScoreLo);
  const auto [q, r] = read_best_offset();
  const int a = static_cast<std::int32_t>(read32(reg::kBestAngle));
  const double pooled_cell = pooled.cell_size();
  out.coarse.pose = {rq.start.x + q * pooled_cell, rq.start.y + r * pooled_cell,
                     normalize_angle(rq.start.theta + a * c.window.angular_step_rad)};
  out.coarse.candidates = window_candidates(n, na);
  out.coarse.evaluated = out.coarse.candidates;
  const auto px = static_cast<std::int32_t>(read32(reg::kMatchPoseX));
  const auto py = static_cast<std::int32_t>(read32(reg::kMatchPoseY));
  const auto pt = static_cast<std::int32_t>(read32(reg::kMatchPoseTheta));
  out.pose = {level_->origin().x() + (to_double(px, cf) + 0.5 + window_x_) * cell,
              level_->origin().y() + (to_double(py, cf) + 0.5 + window_y_) * cell,
              normalize_angle(std::ldexp(static_cast<double>(pt), -d.angle_bits()))};
  out.at_pose = in_world_units(read_results_in_cells());
  const std::uint32_t counts = read32(reg::kMatchCounts);
  out.iterations = static_cast<int>(counts & 0xFFFFu);
  out.evaluations = static_cast<int>(counts >> 16);
  out.converged = (read32(reg::kMatchStatus) & reg::kMatchConverged) != 0;
  // The host's part: the result's rank check and conversion (one solve's worth).
  ledger_.host_solve_cycles += config_.timing.host_solve_cycles;
  return out;
}

FixedPointEngine::FixedPointEngine(const AcceleratorConfig& config)
    : FixedPointEngine(std::make_unique<AcceleratorModel>(config), config) {}

FixedPointEngine::FixedPointEngine(std::unique_ptr<AcceleratorBus> bus,
                                   const AcceleratorConfig& config)
    : bus_(std::move(bus)), driver_(std::make_unique<AcceleratorDriver>(*bus_, config)) {}

}  // namespace nlocsm::accel
