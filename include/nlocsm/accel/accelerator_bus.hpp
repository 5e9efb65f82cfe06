#pragma once
// The accelerator as the SoC sees it (Section 4.1): 32-bit control and result registers on an
// AXI-Lite bus, and AXI-Stream DMA channels that fill the map and scan local memories. The
// driver talks only to this interface, so a register-level RTL simulation can replace the C++
// model behind it.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

namespace nlocsm::accel {

namespace reg {
inline constexpr std::uint32_t kCtrl =
    0x00;  ///< bit 0 start, bits 2:1 mode (0 score, 1 H/K, 2 search)
inline constexpr std::uint32_t kStatus =
    0x04;  ///< bit 0 busy, bit 1 done (write 1 clears), bit 2 error
inline constexpr std::uint32_t kMapRowLen = 0x08;  ///< map width in cells (row_len of eqs. 5-8)
inline constexpr std::uint32_t kMapRows = 0x0C;
inline constexpr std::uint32_t kPoints = 0x10;  ///< points in the scan memory
inline constexpr std::uint32_t kPoseX = 0x14;   ///< coordinate format, two's complement
inline constexpr std::uint32_t kPoseY = 0x18;
inline constexpr std::uint32_t kPoseTheta = 0x1C;  ///< angle register, radians
inline constexpr std::uint32_t kTarget = 0x20;     ///< residual target, value format
inline constexpr std::uint32_t kScoreLo = 0x24;
inline constexpr std::uint32_t kScoreHi = 0x28;
/// Search mode: candidate translations -n .. n cells in x and in y (n <= kSearchStepsMax).
inline constexpr std::uint32_t kSearchSteps = 0x2C;
/// Search mode result: the best candidate's offset, bits 15:0 q (x), 31:16 r (y), signed.
inline constexpr std::uint32_t kBestOffset = 0x30;
/// H diagonal 0..2, H off-diagonal (01, 02, 12), K 0..2, sum f^2: ten 64-bit (lo, hi) pairs.
inline constexpr std::uint32_t kResults = 0x40;
inline constexpr std::uint32_t kCyclesLo = 0x90;  ///< clocks spent busy since reset
inline constexpr std::uint32_t kCyclesHi = 0x94;

// Build information, every configuration (read-only): ID, version and parameters.
inline constexpr std::uint32_t kId = 0x98;       ///< kIdValue
inline constexpr std::uint32_t kVersion = 0x9C;  ///< register map version: major 31:16, minor 15:0
/// Datapath widths and the interval, a byte each, low byte first: PARAM0 SINCOS_BITS,
/// CORDIC_ITERATIONS, ANGLE_FRAC, INITIATION_INTERVAL; PARAM1 COORD_INT, COORD_FRAC, VALUE_INT,
/// WEIGHT_FRAC; PARAM2 VALUE_FRAC, GRADIENT_FRAC, RESIDUAL_FRAC, JACOBIAN_INT; PARAM3
/// JACOBIAN_FRAC, ACCUMULATOR_INT, ACCUMULATOR_FRAC, 0.
inline constexpr std::uint32_t kParam0 = 0xA0;
inline constexpr std::uint32_t kParam1 = 0xA4;
inline constexpr std::uint32_t kParam2 = 0xA8;
inline constexpr std::uint32_t kParam3 = 0xAC;
inline constexpr std::uint32_t kMapBytes = 0xB0;    ///< MAP_BYTES
inline constexpr std::uint32_t kScanPoints = 0xB4;  ///< SCAN_POINTS
/// bit 0 read master, bit 1 registered products, bits 15:8 M_AXI_DATA_W, 23:16
/// M_AXI_ADDR_W, 31:24 M_AXI_MAX_BURST - 1 (the three fields 0 without a read master).
inline constexpr std::uint32_t kFeatures = 0xB8;
inline constexpr std::uint32_t kIdValue = 0x4E4C4353;  ///< "NLCS"
inline constexpr std::uint32_t kVersionValue = 0x0001'0000;
inline constexpr std::uint32_t kFeatureReadMaster = 1u << 0;
inline constexpr std::uint32_t kFeatureRegisteredProducts = 1u << 1;
// The read master's registers (only with one; otherwise unmapped).
inline constexpr std::uint32_t kMapAddrLo = 0xC0;  ///< system-memory address, a multiple of 4
inline constexpr std::uint32_t kMapAddrHi = 0xC4;
inline constexpr std::uint32_t kMapLength = 0xC8;  ///< bytes, at most MAP_BYTES
inline constexpr std::uint32_t kScanAddrLo = 0xCC;
inline constexpr std::uint32_t kScanAddrHi = 0xD0;
inline constexpr std::uint32_t kScanLength = 0xD4;  ///< bytes, at most 8 x SCAN_POINTS
inline constexpr std::uint32_t kFetch = 0xD8;       ///< bit 0 map, bit 1 scan (map first); reads 0
inline constexpr std::uint32_t kFetchMap = 1u << 0;
inline constexpr std::uint32_t kFetchScan = 1u << 1;
inline constexpr std::uint32_t kStatusFetching = 1u << 3;
inline constexpr std::uint32_t kStatusFetchDone = 1u << 4;   ///< write 1 clears; also irq
inline constexpr std::uint32_t kStatusFetchError = 1u << 5;  ///< an RRESP error; write 1 clears

// The whole-match unit's registers (only with one, FEATURES bit 2; otherwise unmapped).
inline constexpr std::uint32_t kPoolRowLen = 0x100;  ///< pooled map width in cells
inline constexpr std::uint32_t kPoolRows = 0x104;
/// A pooled cell is 2^POOL_SHIFT full cells a side (3 bits); the windows share their origin.
inline constexpr std::uint32_t kPoolShift = 0x108;
inline constexpr std::uint32_t kAngleSteps = 0x10C;  ///< angles -na .. na (8 bits)
inline constexpr std::uint32_t kAngleStep = 0x110;   ///< angle format
inline constexpr std::uint32_t kIterations = 0x114;  ///< H/K evaluations after the first (16 bits)
/// bit 0 step control, bit 1 search only (no Gauss-Newton: the score and H/K calls of a
/// configuration with a match unit).
inline constexpr std::uint32_t kMatchFlags = 0x118;
inline constexpr std::uint32_t kTolerance = 0x11C;   ///< coordinate format
inline constexpr std::uint32_t kMaxStep = 0x120;     ///< coordinate format; 0: no cap
inline constexpr std::uint32_t kLengthScale = 0x124; ///< coordinate format
inline constexpr std::uint32_t kMatchPoseX = 0x128;  ///< R: the refined pose, as POSE_X
inline constexpr std::uint32_t kMatchPoseY = 0x12C;
inline constexpr std::uint32_t kMatchPoseTheta = 0x130;
inline constexpr std::uint32_t kBestAngle = 0x134;    ///< R: the best candidate's angle index a
/// R: bits 15:0 accepted steps, 31:16 H/K evaluations.
inline constexpr std::uint32_t kMatchCounts = 0x138;
/// R: bit 0 out of map (no candidate scored), bit 1 singular, bit 2 converged.
inline constexpr std::uint32_t kMatchStatus = 0x13C;
/// R: bytes: SEARCH_LANES, SEARCH_BANKS, FINE_LANES, SOLVE_ENTRY_BITS.
inline constexpr std::uint32_t kParam4 = 0x140;
inline constexpr std::uint32_t kParam5 = 0x144;     ///< R: SOLVE_RHS_BITS
inline constexpr std::uint32_t kPoolBytes = 0x148;  ///< R: POOL_BYTES
/// Where the pooled window lies: a point's pooled cell is (floor(S) >> POOL_SHIFT) + (POOL_X,
/// POOL_Y), S in cells of the full map's window (16 bits each, signed). The pooled window may
/// cover more than the full one.
inline constexpr std::uint32_t kPoolX = 0x14C;
inline constexpr std::uint32_t kPoolY = 0x150;
inline constexpr std::uint32_t kFeatureMatchUnit = 1u << 2;
inline constexpr std::uint32_t kMatchOutOfMap = 1u << 0;
inline constexpr std::uint32_t kMatchSingular = 1u << 1;
inline constexpr std::uint32_t kMatchConverged = 1u << 2;
inline constexpr std::uint32_t kMatchStepControl = 1u << 0;
inline constexpr std::uint32_t kMatchSearchOnly = 1u << 1;

inline constexpr std::uint32_t kCtrlStart = 1u << 0;
inline constexpr std::uint32_t kCtrlModeHessian = 1u << 1;
inline constexpr std::uint32_t kCtrlModeSearch = 2u << 1;
inline constexpr std::uint32_t kCtrlModeMatch = 3u << 1;  ///< with a match unit; else refused
inline constexpr std::uint32_t kCtrlModeMask = 3u << 1;
inline constexpr std::uint32_t kStatusBusy = 1u << 0;
inline constexpr std::uint32_t kStatusDone = 1u << 1;
inline constexpr std::uint32_t kStatusError = 1u << 2;
}  // namespace reg

/// What a call computes (CTRL bits 2:1).
enum class CallMode { kScore = 0, kHessian = 1, kSearch = 2, kMatch = 3 };

/// Bytes per AXI4-Stream beat; the accelerator takes one beat per clock.
inline constexpr std::size_t kStreamBeatBytes = 4;
/// Largest SEARCH_STEPS (a 5-bit register): +-31 cells of the resident map.
inline constexpr int kSearchStepsMax = 31;

enum class StreamChannel {
  kMap,   ///< cells, row-major from row 0 (bottom); resets the map write pointer
  kScan,  ///< points as two little-endian int32 words (x, y, coordinate format)
  kPooledMap,  ///< TDEST 2, with a match unit: the pooled map's cells, as kMap's
};

namespace reg {
/// A channel's read master registers: ADDR_LO, ADDR_HI and LENGTH (the scan's lie 0xC above the
/// map's), and its FETCH bit.
inline constexpr std::uint32_t fetch_register(StreamChannel channel, std::uint32_t map_register) {
  return map_register + (channel == StreamChannel::kScan ? kScanAddrLo - kMapAddrLo : 0u);
}
inline constexpr std::uint32_t addr_lo(StreamChannel channel) {
  return fetch_register(channel, kMapAddrLo);
}
inline constexpr std::uint32_t addr_hi(StreamChannel channel) {
  return fetch_register(channel, kMapAddrHi);
}
inline constexpr std::uint32_t length(StreamChannel channel) {
  return fetch_register(channel, kMapLength);
}
inline constexpr std::uint32_t fetch_bit(StreamChannel channel) {
  return channel == StreamChannel::kMap ? kFetchMap : kFetchScan;
}
static_assert(addr_lo(StreamChannel::kScan) == kScanAddrLo &&
              addr_hi(StreamChannel::kScan) == kScanAddrHi &&
              length(StreamChannel::kScan) == kScanLength);
}  // namespace reg

class AcceleratorBus {
 public:
  virtual ~AcceleratorBus() = default;
  virtual void write_register(std::uint32_t address, std::uint32_t value) = 0;
  virtual std::uint32_t read_register(std::uint32_t address) = 0;
  /// A DMA transfer into local memory; returns the clocks it took.
  virtual std::uint64_t stream(StreamChannel channel, std::span<const std::uint8_t> bytes) = 0;
  /// Blocks until the completion interrupt.
  virtual void wait_for_interrupt() = 0;
  /// Places bytes in system memory, where the read master fetches from (buses of a build with
  /// one); the default has no system memory and throws std::logic_error.
  virtual void write_system_memory(std::uint64_t address, std::span<const std::uint8_t> bytes) {
    (void)address;
    (void)bytes;
    throw std::logic_error("this accelerator bus has no system memory");
  }
};

}  // namespace nlocsm::accel
