#include "nlocsm/accel/accelerator_model.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "nlocsm/correlative_search.hpp"

namespace nlocsm::accel {
namespace {

std::uint32_t lo(std::uint64_t v) {
  return static_cast<std::uint32_t>(v);
}
std::uint32_t hi(std::uint64_t v) {
  return static_cast<std::uint32_t>(v >> 32);
}
std::uint32_t as_word(std::int64_t v) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(v));
}
std::int64_t from_word(std::uint32_t v) {
  return static_cast<std::int32_t>(v);
}
// POOL_X and POOL_Y: 16-bit signed pooled cells.
constexpr FixedFormat kPoolOffset{16, 0};

// A length register keeps the bits that hold its memory's capacity.
std::uint32_t length_mask(std::uint32_t capacity) {
  return static_cast<std::uint32_t>((std::uint64_t{1} << std::bit_width(capacity)) - 1);
}

}  // namespace

AcceleratorModel::AcceleratorModel(const AcceleratorConfig& config)
    : config_(validated(config)), datapath_(config.datapath) {
  if (config_.match_unit.enabled) match_unit_ = std::make_unique<MatchUnit>(config_);
}

void AcceleratorModel::write_register(std::uint32_t address, std::uint32_t value) {
  const DatapathConfig& d = config_.datapath;
  if (fetch_write(address, value)) return;
  if (match_write(address, value)) return;
  switch (address) {
    case reg::kCtrl:
      if (value & reg::kCtrlStart) start(value);
      break;
    case reg::kStatus:
      status_ &= ~(value & (reg::kStatusDone | reg::kStatusError | reg::kStatusFetchDone |
                            reg::kStatusFetchError));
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
      pose_x_ = wrap(from_word(value), d.coordinate());
      break;
    case reg::kPoseY:
      pose_y_ = wrap(from_word(value), d.coordinate());
      break;
    case reg::kPoseTheta:
      pose_theta_ = wrap(from_word(value), d.angle());
      break;
    case reg::kTarget:
      target_ = wrap(from_word(value), d.value());
      break;
    case reg::kSearchSteps:
      search_steps_ = value & static_cast<std::uint32_t>(kSearchStepsMax);
      break;
    default:
      break;  // read-only or unmapped: ignored
  }
}

std::uint32_t AcceleratorModel::read_register(std::uint32_t address) {
  const std::int64_t results[10] = {
      result_.h_diag[0], result_.h_diag[1], result_.h_diag[2], result_.h_off[0], result_.h_off[1],
      result_.h_off[2],  result_.k[0],      result_.k[1],      result_.k[2],     result_.e};
  if (address >= reg::kResults && address < reg::kResults + 80 && address % 4 == 0) {
    const std::uint32_t word = (address - reg::kResults) / 4;
    const auto v = static_cast<std::uint64_t>(results[word / 2]);
    return word % 2 == 0 ? lo(v) : hi(v);
  }
  if (address == reg::kId) return reg::kIdValue;
  if (address == reg::kVersion) return reg::kVersionValue;
  if (address >= reg::kParam0 && address <= reg::kFeatures && address % 4 == 0) {
    return build_registers(config_)[(address - reg::kParam0) / 4];
  }
  if (std::uint32_t v = 0; fetch_read(address, v)) return v;
  if (std::uint32_t v = 0; match_read(address, v)) return v;
  switch (address) {
    case reg::kStatus:
      return status_;
    case reg::kMapRowLen:
      return map_row_len_;
    case reg::kMapRows:
      return map_rows_;
    case reg::kPoints:
      return points_;
    case reg::kPoseX:
      return as_word(pose_x_);
    case reg::kPoseY:
      return as_word(pose_y_);
    case reg::kPoseTheta:
      return as_word(pose_theta_);
    case reg::kTarget:
      return as_word(target_);
    case reg::kScoreLo:
      return lo(result_.score);
    case reg::kScoreHi:
      return hi(result_.score);
    case reg::kSearchSteps:
      return search_steps_;
    case reg::kBestOffset:
      return (static_cast<std::uint32_t>(best_r_) << 16) |
             (static_cast<std::uint32_t>(best_q_) & 0xFFFFu);
    case reg::kCyclesLo:
      return lo(cycles_);
    case reg::kCyclesHi:
      return hi(cycles_);
    default:
      return 0;  // CTRL is write-only; unmapped addresses read 0
  }
}

std::uint64_t AcceleratorModel::stream(StreamChannel channel, std::span<const std::uint8_t> bytes) {
  const TimingConfig& t = config_.timing;
  if (channel == StreamChannel::kPooledMap) {
    if (!match_unit_) {
      throw std::invalid_argument("AcceleratorModel::stream: no pooled map memory (no match unit)");
    }
    const std::size_t kept = std::min<std::size_t>(bytes.size(), config_.match_unit.pooled_bytes);
    pooled_overflow_ = kept < bytes.size();
    pooled_.cells.assign(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(kept));
    if (pooled_overflow_) status_ |= reg::kStatusError;
    return t.dma_setup_cycles +
           std::max<std::size_t>(1, (bytes.size() + kStreamBeatBytes - 1) / kStreamBeatBytes);
  }
  load(channel, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
  // One 32-bit beat per clock, as the RTL's stream sink accepts them (an empty transfer is one
  // null beat), after the DMA engine's set-up (an assumption about the DMA engine outside the
  // accelerator).
  const std::size_t beats =
      std::max<std::size_t>(1, (bytes.size() + kStreamBeatBytes - 1) / kStreamBeatBytes);
  return t.dma_setup_cycles + beats;
}

void AcceleratorModel::load(StreamChannel channel, std::vector<std::uint8_t> bytes) {
  bool& overflow = overflow_[index(channel)];
  if (channel == StreamChannel::kMap) {
    // Bytes past the memory are dropped; the transfer is then refused at the next start.
    const std::size_t kept = std::min<std::size_t>(bytes.size(), config_.memory.map_bytes);
    overflow = kept < bytes.size();
    bytes.resize(kept);
    map_.cells = std::move(bytes);
    // The match unit's banks place each cell by its row: the layout is MAP_ROW_LEN's now.
    map_layout_row_len_ = map_row_len_;
  } else {
    // Two 32-bit words per point; the memory keeps the coordinate format's bits of each.
    const std::size_t n = bytes.size() / 8;
    const std::size_t kept = std::min<std::size_t>(n, config_.memory.scan_points);
    overflow = kept < n;
    scan_.resize(kept);
    const FixedFormat f = config_.datapath.coordinate();
    for (std::size_t k = 0; k < kept; ++k) {
      std::int32_t xy[2];
      std::memcpy(xy, bytes.data() + 8 * k, 8);
      scan_[k] = {wrap(xy[0], f), wrap(xy[1], f)};
    }
  }
  if (overflow) status_ |= reg::kStatusError;
}

bool AcceleratorModel::fetch_write(std::uint32_t address, std::uint32_t value) {
  if (!config_.fetch.read_master) return false;
  if (address == reg::kFetch) {
    fetch(value);
    return true;
  }
  const int bits = config_.fetch.address_bits;
  const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
  for (const StreamChannel channel : kChannels) {
    std::uint64_t& a = fetch_address_[index(channel)];
    if (address == reg::addr_lo(channel)) {
      a = ((a & ~std::uint64_t{0xFFFFFFFFu}) | value) & mask;
    } else if (address == reg::addr_hi(channel)) {
      a = ((a & 0xFFFFFFFFu) | (std::uint64_t{value} << 32)) & mask;
    } else if (address == reg::length(channel)) {
      fetch_length_[index(channel)] =
          value & length_mask(static_cast<std::uint32_t>(local_memory_bytes(config_, channel)));
    } else {
      continue;
    }
    return true;
  }
  return false;
}

bool AcceleratorModel::fetch_read(std::uint32_t address, std::uint32_t& value) const {
  if (!config_.fetch.read_master) return false;
  if (address == reg::kFetch) {
    value = 0;
    return true;
  }
  for (const StreamChannel channel : kChannels) {
    const std::uint64_t a = fetch_address_[index(channel)];
    if (address == reg::addr_lo(channel)) {
      value = lo(a);
    } else if (address == reg::addr_hi(channel)) {
      value = hi(a);
    } else if (address == reg::length(channel)) {
      value = fetch_length_[index(channel)];
    } else {
      continue;
    }
    return true;
  }
  return false;
}

void AcceleratorModel::write_system_memory(std::uint64_t address,
                                           std::span<const std::uint8_t> bytes) {
  system_memory_.write(address, bytes);
}

// The fetch as the RTL performs it (fetch_registers.sv): the map, then the scan, each a transfer
// into its memory; an RRESP error marks that memory bad (refused at the next start). The model
// is never busy and never has a stream transfer open when a fetch is written, so it never
// refuses one for those reasons; its clocks are not modelled (CYCLES counts calls only).
void AcceleratorModel::fetch(std::uint32_t command) {
  if ((command & (reg::kFetchMap | reg::kFetchScan)) == 0) return;
  for (const StreamChannel channel : kChannels) {
    const std::size_t c = index(channel);
    if ((command & reg::fetch_bit(channel)) &&
        !fetch_refusal(config_, channel, fetch_address_[c], fetch_length_[c]).empty()) {
      status_ |= reg::kStatusError | reg::kStatusFetchDone;
      return;
    }
  }
  for (const StreamChannel channel : kChannels) {
    const std::size_t c = index(channel);
    if (!(command & reg::fetch_bit(channel))) continue;
    FetchedBytes f = fetch_bytes(config_, system_memory_, fetch_address_[c], fetch_length_[c]);
    load(channel, std::move(f.bytes));
    if (f.error) {
      overflow_[c] = true;
      status_ |= reg::kStatusError | reg::kStatusFetchError;
    }
  }
  status_ |= reg::kStatusFetchDone;
}

bool AcceleratorModel::inputs_consistent() const {
  const std::uint64_t cells = std::uint64_t{map_row_len_} * map_rows_;
  // The match unit's map memory puts a point's 2 x 2 cells in four banks: even rows only, and
  // the row length the map was streamed with (its banks and words follow the rows).
  const bool banked_rows =
      !match_unit_ || (map_row_len_ % 2 == 0 && map_layout_row_len_ == map_row_len_);
  return !overflow_[index(StreamChannel::kMap)] && !overflow_[index(StreamChannel::kScan)] &&
         cells == map_.cells.size() && points_ <= scan_.size() && banked_rows;
}

bool AcceleratorModel::match_inputs_consistent() const {
  const std::uint64_t cells = std::uint64_t{pool_row_len_} * pool_rows_;
  return !pooled_overflow_ && cells == pooled_.cells.size() &&
         static_cast<int>(search_steps_) <= config_.match_unit.max_search_steps();
}

bool AcceleratorModel::match_write(std::uint32_t address, std::uint32_t value) {
  if (!match_unit_) return false;
  const DatapathConfig& d = config_.datapath;
  switch (address) {
    case reg::kPoolRowLen:
      pool_row_len_ = value;
      return true;
    case reg::kPoolRows:
      pool_rows_ = value;
      return true;
    case reg::kPoolShift:
      pool_shift_ = value & 7u;
      return true;
    case reg::kAngleSteps:
      angle_steps_ = value & 0xFFu;
      return true;
    case reg::kAngleStep:
      angle_step_ = wrap(from_word(value), d.angle());
      return true;
    case reg::kIterations:
      iterations_ = value & 0xFFFFu;
      return true;
    case reg::kMatchFlags:
      match_flags_ = value & (reg::kMatchStepControl | reg::kMatchSearchOnly);
      return true;
    case reg::kTolerance:
      tolerance_ = wrap(from_word(value), d.coordinate());
      return true;
    case reg::kMaxStep:
      max_step_ = wrap(from_word(value), d.coordinate());
      return true;
    case reg::kLengthScale:
      length_scale_ = wrap(from_word(value), d.coordinate());
      return true;
    case reg::kPoolX:
      pool_x_ = wrap(from_word(value), kPoolOffset);
      return true;
    case reg::kPoolY:
      pool_y_ = wrap(from_word(value), kPoolOffset);
      return true;
    default:
      // The read-only match registers ignore writes; other addresses are not the unit's.
      return address >= reg::kPoolRowLen && address <= reg::kPoolY;
  }
}

bool AcceleratorModel::match_read(std::uint32_t address, std::uint32_t& value) const {
  if (!match_unit_ || address < reg::kPoolRowLen || address > reg::kPoolY || address % 4) {
    return false;
  }
  const MatchUnitConfig& m = config_.match_unit;
  auto b = [](int v, int byte) { return (static_cast<std::uint32_t>(v) & 0xFFu) << (8 * byte); };
  switch (address) {
    case reg::kPoolRowLen: value = pool_row_len_; break;
    case reg::kPoolRows: value = pool_rows_; break;
    case reg::kPoolShift: value = pool_shift_; break;
    case reg::kAngleSteps: value = angle_steps_; break;
    case reg::kAngleStep: value = as_word(angle_step_); break;
    case reg::kIterations: value = iterations_; break;
    case reg::kMatchFlags: value = match_flags_; break;
    case reg::kTolerance: value = as_word(tolerance_); break;
    case reg::kMaxStep: value = as_word(max_step_); break;
    case reg::kLengthScale: value = as_word(length_scale_); break;
    case reg::kMatchPoseX: value = as_word(match_.x); break;
    case reg::kMatchPoseY: value = as_word(match_.y); break;
    case reg::kMatchPoseTheta: value = as_word(match_.theta); break;
    case reg::kBestAngle: value = as_word(match_.best_a); break;
    case reg::kMatchCounts:
      value = (static_cast<std::uint32_t>(match_.iterations) & 0xFFFFu) |
              (static_cast<std::uint32_t>(match_.evaluations) << 16);
      break;
    case reg::kMatchStatus:
      value = (match_.out_of_map ? reg::kMatchOutOfMap : 0u) |
              (match_.singular ? reg::kMatchSingular : 0u) |
              (match_.converged ? reg::kMatchConverged : 0u);
      break;
    case reg::kParam4:
      value = b(m.search_lanes, 0) | b(m.search_banks, 1) | b(m.fine_lanes, 2) |
              b(m.solve_entry_bits, 3);
      break;
    case reg::kParam5: value = static_cast<std::uint32_t>(m.solve_rhs_bits); break;
    case reg::kPoolBytes: value = m.pooled_bytes; break;
    case reg::kPoolX: value = as_word(pool_x_); break;
    case reg::kPoolY: value = as_word(pool_y_); break;
    default: value = 0; break;
  }
  return true;
}

void AcceleratorModel::run_match(const std::vector<PointRegister>& points) {
  pooled_.row_len = pool_row_len_;
  pooled_.rows = pool_rows_;
  MatchRequest rq;
  rq.x = pose_x_, rq.y = pose_y_, rq.theta = pose_theta_, rq.target = target_;
  rq.pool_shift = static_cast<int>(pool_shift_);
  rq.pool_x = pool_x_, rq.pool_y = pool_y_;
  rq.search_steps = static_cast<int>(search_steps_);
  rq.angle_steps = static_cast<int>(angle_steps_);
  rq.angle_step = angle_step_;
  rq.max_iterations = static_cast<int>(iterations_);
  rq.step_control = (match_flags_ & reg::kMatchStepControl) != 0;
  rq.search_only = (match_flags_ & reg::kMatchSearchOnly) != 0;
  rq.tolerance = tolerance_, rq.max_step = max_step_, rq.length_scale = length_scale_;
  match_ = match_unit_->run(map_, pooled_, points, rq);
  result_ = match_.at_pose;
  result_.score = match_.raw_score;
  best_q_ = match_.best_q;
  best_r_ = match_.best_r;
  cycles_ += match_.cycles;
}

std::uint64_t AcceleratorModel::call_cycles(CallMode mode, std::uint32_t points,
                                            int search_steps) const {
  if (match_unit_ && mode == CallMode::kHessian) return evaluation_cycles(config_, points);
  const std::int64_t side = mode == CallMode::kSearch ? 2 * search_steps + 1 : 1;
  const EngineMode engine_mode =
      mode == CallMode::kHessian ? EngineMode::kHessian : EngineMode::kScore;
  return static_cast<std::uint64_t>(datapath_.cordic().latency_cycles()) +
         static_cast<std::uint64_t>(
             pipeline_cycles(config_.timing, engine_mode, std::int64_t{points} * side * side));
}

void AcceleratorModel::start(std::uint32_t ctrl) {
  result_ = {};
  best_q_ = best_r_ = 0;
  if (match_unit_) match_ = {};
  status_ &= ~reg::kStatusDone;
  const auto mode = static_cast<CallMode>((ctrl & reg::kCtrlModeMask) >> 1);
  const bool match_mode = mode == CallMode::kMatch;
  // With a match unit the coarse modes are its search (MATCH_FLAGS search only): its lanes
  // replace the legacy datapath, whose H/K mode they run.
  const bool coarse_mode = mode == CallMode::kScore || mode == CallMode::kSearch;
  if (!inputs_consistent() || (match_mode && (!match_unit_ || !match_inputs_consistent())) ||
      (match_unit_ && coarse_mode)) {
    // Refused: nothing runs, done and error at once.
    status_ |= reg::kStatusError | reg::kStatusDone;
    return;
  }
  map_.row_len = map_row_len_;
  map_.rows = map_rows_;
  const std::vector<PointRegister> points(scan_.begin(), scan_.begin() + points_);
  if (match_mode) {
    run_match(points);
    status_ |= reg::kStatusDone;
    return;
  }
  const SinCos trig = datapath_.cordic().compute(pose_theta_);
  if (match_unit_) {
    // H/K in the unit's lanes: their sums and their clocks.
    result_ = match_unit_->evaluate(points, {pose_x_, pose_y_, trig}, map_, target_);
    cycles_ += evaluation_cycles(config_, points_);
    status_ |= reg::kStatusDone;
    return;
  }
  if (mode == CallMode::kHessian) {
    result_ = datapath_.hessian_derivs(points, {pose_x_, pose_y_, trig}, map_, target_);
  } else {
    // Candidates row by row (r), in each column by column (q); the pose moves by whole cells,
    // saturating in the coordinate format. The host's rule picks the best (BestCandidate).
    const int n = mode == CallMode::kSearch ? static_cast<int>(search_steps_) : 0;
    const FixedFormat cf = config_.datapath.coordinate();
    const std::int64_t cell = std::int64_t{1} << cf.frac;
    BestCandidate best;
    for (int r = -n; r <= n; ++r) {
      for (int q = -n; q <= n; ++q) {
        const PoseRegisters pose{saturate(pose_x_ + q * cell, cf), saturate(pose_y_ + r * cell, cf),
                                 trig};
        if (best.offer(datapath_.score(points, pose, map_), q * q + r * r)) {
          best_q_ = q;
          best_r_ = r;
        }
      }
    }
    result_.score = best.raw;
  }
  cycles_ += call_cycles(mode, points_, static_cast<int>(search_steps_));
  status_ |= reg::kStatusDone;
}

}  // namespace nlocsm::accel
