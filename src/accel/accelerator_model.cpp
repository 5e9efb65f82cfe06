#include "nlocsm/accel/accelerator_model.hpp"

#include <cstring>

namespace nlocsm::accel {
namespace {

std::int64_t sign_extend(std::uint32_t v) {
  return static_cast<std::int32_t>(v);
}

std::uint32_t lo(std::int64_t v) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(v));
}
std::uint32_t hi(std::int64_t v) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(v) >> 32);
}

}  // namespace

AcceleratorModel::AcceleratorModel(const AcceleratorConfig& config)
    : config_(config), datapath_(config.datapath) {}

void AcceleratorModel::write_register(std::uint32_t address, std::uint32_t value) {
  switch (address) {
    case reg::kCtrl:
      if (value & reg::kCtrlStart) run((value & reg::kCtrlModeHessian) != 0);
      break;
    case reg::kStatus:
      status_ &= ~(value & (reg::kStatusDone | reg::kStatusError));
      break;
    case reg::kMapRowLen:
      map_row_len_ = value;
      break;
    case reg::kMapRows:
      map_rows_ = value;
      break;
    case reg::kPoints:
      points_ = value;
      break;
    case reg::kPoseX:
      pose_x_ = sign_extend(value);
      break;
    case reg::kPoseY:
      pose_y_ = sign_extend(value);
      break;
    case reg::kPoseTheta:
      pose_theta_ = sign_extend(value);
      break;
    case reg::kTarget:
      target_ = sign_extend(value);
      break;
    default:
      break;  // read-only or unmapped: ignored, as the bus would
  }
}

std::uint32_t AcceleratorModel::read_register(std::uint32_t address) {
  const std::int64_t results[10] = {
      result_.h_diag[0], result_.h_diag[1], result_.h_diag[2], result_.h_off[0], result_.h_off[1],
      result_.h_off[2],  result_.k[0],      result_.k[1],      result_.k[2],     result_.e};
  if (address >= reg::kResults && address < reg::kResults + 80) {
    const std::uint32_t word = (address - reg::kResults) / 4;
    return word % 2 == 0 ? lo(results[word / 2]) : hi(results[word / 2]);
  }
  switch (address) {
    case reg::kStatus:
      return status_;
    case reg::kMapRowLen:
      return map_row_len_;
    case reg::kMapRows:
      return map_rows_;
    case reg::kPoints:
      return points_;
    case reg::kScoreLo:
      return lo(static_cast<std::int64_t>(result_.score));
    case reg::kScoreHi:
      return hi(static_cast<std::int64_t>(result_.score));
    case reg::kCyclesLo:
      return lo(static_cast<std::int64_t>(cycles_));
    case reg::kCyclesHi:
      return hi(static_cast<std::int64_t>(cycles_));
    default:
      return 0;
  }
}

std::uint64_t AcceleratorModel::stream(StreamChannel channel, std::span<const std::uint8_t> bytes) {
  const TimingConfig& t = config_.timing;
  const std::uint64_t clocks =
      t.dma_setup_cycles + (bytes.size() + t.dma_bytes_per_cycle - 1) / t.dma_bytes_per_cycle;
  cycles_ += clocks;
  if (channel == StreamChannel::kMap) {
    if (bytes.size() > config_.memory.map_bytes) status_ |= reg::kStatusError;
    map_.cells.assign(bytes.begin(), bytes.end());
  } else {
    const std::size_t n = bytes.size() / 8;
    // Two coordinate registers per point in the scan memory.
    const std::size_t point_bytes = 2 * ((config_.datapath.coordinate().bits + 7) / 8);
    if (n * point_bytes > config_.memory.scan_bytes) status_ |= reg::kStatusError;
    scan_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      std::int32_t xy[2];
      std::memcpy(xy, bytes.data() + 8 * k, 8);
      scan_[k] = {xy[0], xy[1]};
    }
  }
  return clocks;
}

void AcceleratorModel::run(bool hessian) {
  status_ |= reg::kStatusBusy;
  map_.row_len = static_cast<int>(map_row_len_);
  map_.rows = static_cast<int>(map_rows_);
  if (static_cast<std::uint64_t>(map_row_len_) * map_rows_ != map_.cells.size() ||
      points_ > scan_.size()) {
    status_ = (status_ & ~reg::kStatusBusy) | reg::kStatusError | reg::kStatusDone;
    result_ = {};
    return;
  }
  const std::vector<PointRegister> points(scan_.begin(), scan_.begin() + points_);
  PoseRegisters pose{pose_x_, pose_y_, datapath_.cordic().compute(pose_theta_)};
  result_ = {};
  const EngineMode mode = hessian ? EngineMode::kHessian : EngineMode::kScore;
  if (hessian) {
    result_ = datapath_.hessian_derivs(points, pose, map_, target_);
  } else {
    result_.score = datapath_.score(points, pose, map_);
  }
  cycles_ += static_cast<std::uint64_t>(datapath_.cordic().latency_cycles()) +
             static_cast<std::uint64_t>(
                 pipeline_cycles(config_.timing, mode, static_cast<int>(points.size())));
  status_ = (status_ & ~reg::kStatusBusy) | reg::kStatusDone;
}

}  // namespace nlocsm::accel
