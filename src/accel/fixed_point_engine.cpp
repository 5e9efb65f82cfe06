#include "nlocsm/accel/fixed_point_engine.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "nlocsm/accel/fixed_point.hpp"
#include "nlocsm/accel/read_master.hpp"

namespace nlocsm::accel {
namespace {

std::uint32_t as_register(std::int64_t raw) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(raw));
}

}  // namespace

AcceleratorDriver::AcceleratorDriver(AcceleratorBus& bus, const AcceleratorConfig& config)
    : bus_(bus), config_(validated(config)) {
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
  const std::string diff = build_mismatch(config_, id, version, read);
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
    const double cx = std::isfinite(pose.x) ? (pose.x - level.origin().x()) * ic : 0.0;
    const double cy = std::isfinite(pose.y) ? (pose.y - level.origin().y()) * ic : 0.0;
    auto place = [](double c, int size, int total) {
      const double start = std::clamp(c - size / 2.0, 0.0, static_cast<double>(total - size));
      return static_cast<int>(start);
    };
    x0 = place(cx, w, level.width());
    y0 = place(cy, h, level.height());
    if (resident_level_ == &level && window_w_ == w && window_h_ == h) {
      // Keep the resident window while the pose stays in its middle half: one upload per level
      // per scan, not per pose of the search.
      const bool inside = std::abs(cx - (window_x_ + w / 2.0)) <= w / 4.0 &&
                          std::abs(cy - (window_y_ + h / 2.0)) <= h / 4.0;
      if (inside || (x0 == window_x_ && y0 == window_y_)) return;
    }
  } else if (resident_level_ == &level) {
    return;
  }
  // Local memory holds c / 256: the host rescales the grid's c / 255 (255 saturates at 255/256).
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const int c = level.at(x0 + i, y0 + j);
      bytes[static_cast<std::size_t>(j) * w + i] =
          static_cast<std::uint8_t>(std::min(255, (c * 256 + 127) / 255));
    }
  }
  write(reg::kMapRowLen, static_cast<std::uint32_t>(w));
  write(reg::kMapRows, static_cast<std::uint32_t>(h));
  ledger_.map_transfer_cycles += transfer(StreamChannel::kMap, bytes);
  ++ledger_.map_transfers;
  ledger_.map_bytes += bytes.size();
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
  const FixedFormat f = config_.datapath.coordinate();
  const double ic = level_->inv_cell_size();
  write(reg::kPoseX,
        as_register(quantize((pose.x - level_->origin().x()) * ic - window_x_ - centre_offset, f)));
  write(reg::kPoseY,
        as_register(quantize((pose.y - level_->origin().y()) * ic - window_y_ - centre_offset, f)));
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
  (mode == CallMode::kHessian ? ledger_.hessian_cycles : ledger_.score_cycles) +=
      device_cycles() - before;
  if (status & reg::kStatusError) {
    // The driver keeps maps and scans within the memories, so this is a fault, not bad input.
    throw std::runtime_error(
        "accelerator refused a call (STATUS.error): a map or scan larger than its memory, or "
        "sizes that disagree with the memories");
  }
}

std::uint64_t AcceleratorDriver::score(const Pose2D& pose) {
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
    const std::uint32_t offset = bus_.read_register(reg::kBestOffset);
    ledger_.bus_cycles += config_.timing.bus_access_cycles;
    const int q = static_cast<std::int16_t>(offset & 0xFFFFu);
    const int r = static_cast<std::int16_t>(offset >> 16);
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
  double v[10];
  const FixedFormat acc = d.accumulator();
  for (int q = 0; q < 10; ++q) {
    v[q] = to_double(static_cast<std::int64_t>(read64(reg::kResults + 8 * q)), acc);
  }
  HessianDerivs hd;
  hd.H << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  hd.K << v[6], v[7], v[8];
  hd.cost = v[9];
  return hd;
}

HessianDerivs AcceleratorDriver::hessian_derivs(const Pose2D& pose, float target) {
  HessianDerivs hd = hessian_derivs_in_cells(pose, target);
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
  ledger_.host_solve_cycles += config_.timing.host_solve_cycles;
  return hd;
}

FixedPointEngine::FixedPointEngine(const AcceleratorConfig& config)
    : FixedPointEngine(std::make_unique<AcceleratorModel>(config), config) {}

FixedPointEngine::FixedPointEngine(std::unique_ptr<AcceleratorBus> bus,
                                   const AcceleratorConfig& config)
    : bus_(std::move(bus)), driver_(std::make_unique<AcceleratorDriver>(*bus_, config)) {}

}  // namespace nlocsm::accel
