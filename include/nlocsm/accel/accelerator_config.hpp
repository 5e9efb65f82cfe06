#pragma once
// Every parameter of the accelerator model: bit widths of the datapath, pipeline timing, memory
// and bus figures, clock and power. The defaults are the paper's where it gives them (marked
// "paper"); the others are stated assumptions.

#include <array>
#include <cstdint>

#include "nlocsm/accel/fixed_point.hpp"

namespace nlocsm::accel {

struct DatapathConfig {
  int sincos_bits = 15;  ///< paper: sin/cos in 15-bit fixed point (s0.14, 1 saturates)
  int cordic_iterations = 14;
  int angle_frac = 0;  ///< pose angle register fractional bits; 0: sin/cos bits + 2
  // Fractional bits of each signal (paper: "8-bit fixed point" for all of them).
  int coordinate_frac = 8;   ///< points, pose, S_i, dS/dtheta (cells)
  int weight_frac = 8;       ///< interpolation weights x - x0, y - y0 and their complements
  int value_frac = 8;        ///< cells inside the datapath, row values, interpolated M, target
  int gradient_frac = 8;     ///< grad M (per cell)
  int residual_frac = 8;     ///< f = target - M
  int jacobian_frac = 8;     ///< j1, j2, j3
  int accumulator_frac = 8;  ///< H, K, sum f^2
  // Integer bits (sign excluded) chosen for maps up to 32768 cells a side and up to 512 points:
  int coordinate_int = 15;   ///< points, pose, S_i, dS/dtheta in cells: +-32768
  int value_int = 2;         ///< weights, M, gradient (per cell), f: |.| <= 2
  int jacobian_int = 16;     ///< j3 = grad . dS/dtheta: |.| <= 2 * 32768
  int accumulator_int = 41;  ///< H, K, sum f^2: 512 points of j3^2 <= 2^32 each

  /// Sets the fractional bits of every signal at once (the paper's single "8-bit" figure).
  void set_frac_bits(int frac) {
    coordinate_frac = weight_frac = value_frac = gradient_frac = residual_frac = jacobian_frac =
        accumulator_frac = frac;
  }

  FixedFormat sincos() const { return {sincos_bits, sincos_bits - 1}; }
  /// Fractional bits of the angle register (radians): enough not to limit the CORDIC.
  int angle_bits() const { return angle_frac > 0 ? angle_frac : sincos_bits + 2; }
  /// The angle register: radians in [-4, 4).
  FixedFormat angle() const { return {angle_bits() + 3, angle_bits()}; }
  FixedFormat coordinate() const { return {1 + coordinate_int + coordinate_frac, coordinate_frac}; }
  FixedFormat weight() const { return {1 + value_int + weight_frac, weight_frac}; }
  FixedFormat value() const { return {1 + value_int + value_frac, value_frac}; }
  FixedFormat gradient() const { return {1 + value_int + gradient_frac, gradient_frac}; }
  FixedFormat residual() const { return {1 + value_int + residual_frac, residual_frac}; }
  FixedFormat jacobian() const { return {1 + jacobian_int + jacobian_frac, jacobian_frac}; }
  FixedFormat accumulator() const {
    return {1 + accumulator_int + accumulator_frac, accumulator_frac};
  }
};

/// The paper's widths: every fractional width 8, sin/cos 15 bits, 14 CORDIC iterations.
inline DatapathConfig paper_datapath() {
  return {};
}

/// Widths that keep NRMSE(H) < 0.05 and NRMSE(K) < 0.04 on every pose of the nrmse experiment
/// (docs/precision.md): the coordinate path (sin/cos, CORDIC, angle, coordinates) and the
/// interpolation (weights, values, f) widened, each to where narrowing it starts to cost
/// accuracy; gradient, J and the accumulators keep the paper's 8.
inline DatapathConfig precise_datapath() {
  DatapathConfig d;
  d.sincos_bits = 24;
  d.cordic_iterations = 22;
  d.angle_frac = 22;
  d.coordinate_frac = 14;
  d.weight_frac = 11;
  d.value_frac = 11;
  d.gradient_frac = 8;
  d.residual_frac = 10;
  d.jacobian_frac = 8;
  d.accumulator_frac = 8;
  return d;
}

struct TimingConfig {
  /// Clocks of the five subtasks (paper, Figure 11): coordinates 3, map read 6, gradient 5,
  /// matrix multiplier 3, matrix MAC 6.
  std::array<int, 5> stage_cycles{3, 6, 5, 3, 6};
  /// Clocks between points entering the pipeline: 0 = the longest stage (paper: 6, a
  /// synchronous pipeline whose five stages advance together, latency 5 x 6 = 30). 1 models a
  /// fully pipelined unit with a banked map memory (four reads per clock).
  int initiation_interval = 0;
  /// Every multiplier's full product is registered before it is rounded (the RTL's
  /// REGISTERED_PRODUCTS = 1; DSP48E1 MREG/PREG, SB_MAC16 output registers), so that no
  /// multiply shares a clock with its rounding or an adder. The arithmetic is the same. In a
  /// synchronous pipeline (interval >= the longest stage, the paper's 6) the registers fit the
  /// slots and no clock changes; in a pipelined one the stages take kRegisteredProductCycles
  /// more (stage_clocks()).
  bool registered_products = false;
  /// One AXI-Lite register write or read: measured on the RTL with a master that does not stall
  /// (address and data in the first clock, the response in the second; tests/rtl). The stream
  /// sink takes one 32-bit beat per clock (kStreamBeatBytes).
  int bus_access_cycles = 2;
  // Assumptions about what lies outside the accelerator (not in the paper):
  int dma_setup_cycles = 32;    ///< the DMA engine's set-up per transfer
  int host_solve_cycles = 400;  ///< 3x3 solve + pose update per Gauss-Newton iteration
  int interrupt_cycles = 20;    ///< from the irq output to the host reading results
};

struct MemoryConfig {
  std::uint32_t map_bytes = 256 * 1024;  ///< paper (ASIC): 256 KB SRAM for the grid map
  /// Points the scan memory holds (the paper's ASIC has 3 KB for the LiDAR points: 512 points
  /// of two 24-bit coordinates).
  std::uint32_t scan_points = 512;
};

/// Power figures of the paper, used to turn cycles into energy. They are the paper's figures,
/// not measurements of this model.
struct PowerConfig {
  double clock_hz = 100e6;  ///< paper: Zynq-7020 at 100 MHz
  double power_w = 0.79;    ///< paper: 0.79 W at 100 MHz (FPGA); 65 nm ASIC: 11.2 mW at 116 MHz
};

/// How the host drives the accelerator.
struct DriverConfig {
  /// The coarse search by the accelerator's search mode (one call per angle); false: one score
  /// call per candidate pose, the host loop of Algorithm 1.
  bool hardware_search = true;
};

/// The AXI4 read master (rtl: READ_MASTER and the M_AXI_* parameters of nlocsm_accel): the
/// accelerator fetches the map and the scan from system memory (docs/accelerator.md, "The read
/// master"), so that a Zynq design needs only an HP port.
struct FetchConfig {
  bool read_master = false;  ///< present in the hardware
  int data_bits = 64;        ///< M_AXI_DATA_W: 32 or 64
  int address_bits = 32;     ///< M_AXI_ADDR_W
  int max_burst = 256;       ///< M_AXI_MAX_BURST: 256 (AXI4) or 16 (AXI3-compatible ports)
  // validate(const FetchConfig&) (read_master.hpp) checks the fields.
  /// With a read master the driver fetches from these system-memory buffers instead of
  /// streaming (false: it streams anyway).
  bool driver_fetches = true;
  std::uint64_t map_buffer = 0x1000'0000;
  std::uint64_t scan_buffer = 0x1008'0000;
  /// Assumption for the cycle ledger (the RTL's own fetch clocks depend on the memory): clocks
  /// from a burst's address to its first data beat, counted once per fetch (the master keeps
  /// bursts in flight; estimated_fetch_cycles adds a clock per burst).
  int memory_latency_cycles = 24;
};

/// The whole-match unit (configuration "wide", rtl: MATCH_UNIT = 1): the coarse search over the
/// window and Gauss-Newton with its 3x3 solve and step control on chip, in one call (CTRL mode
/// 3), from both map levels resident (docs/accelerator.md, "The whole match on chip").
struct MatchUnitConfig {
  bool enabled = false;
  /// Search: points scored at once, each lane reading a row of up to search_banks neighbouring
  /// pooled cells per clock (replicated, banked pooled-map memory).
  int search_lanes = 8;
  /// Banks of a pooled-map replica (cell address mod banks): a row of the window's 2n + 1
  /// translations in one read, so n <= (search_banks - 1) / 2.
  int search_banks = 8;
  /// Gauss-Newton: points per clock (the full map in four banks, (x + 2y) mod 4, two ports each:
  /// two points per copy).
  int fine_lanes = 2;
  std::uint32_t pooled_bytes = 64 * 1024;  ///< the pooled map memory (each replica)
  /// The fixed-point solve (FixedPointSolver): H normalised by powers of two to entries of
  /// solve_entry_bits (sign included), K to solve_rhs_bits (docs/precision.md sets both).
  int solve_entry_bits = 18;
  int solve_rhs_bits = 25;

  /// Largest SEARCH_STEPS the lanes take (a row of 2n + 1 cells in one read).
  int max_search_steps() const { return (search_banks - 1) / 2; }
};

struct AcceleratorConfig {
  DatapathConfig datapath;
  MatchUnitConfig match_unit;
  TimingConfig timing;
  MemoryConfig memory;
  PowerConfig power;
  DriverConfig driver;
  FetchConfig fetch;
};

/// The paper's 65 nm ASIC operating point.
inline PowerConfig asic_power() {
  return {116e6, 11.2e-3};
}

}  // namespace nlocsm::accel
