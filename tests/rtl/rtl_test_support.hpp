#pragma once
// Helpers shared by the RTL tests: the built configurations by name, the models a test runs on
// (RTL or gate level), the model and the RTL side by side, and the registers read the same way
// from both.

#include <cstdint>
#include <cstdio>
#include <ostream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "nlocsm/accel/accelerator_bus.hpp"
#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/read_master.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"

namespace nlocsm::rtlsim::rtltest {

inline const RtlConfiguration& configuration(const std::string& name) {
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (c.name == name) return c;
  }
  throw std::logic_error("no RTL configuration " + name);
}

inline std::vector<std::string> configuration_names(bool with_match_unit = true) {
  std::vector<std::string> v;
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (with_match_unit || !c.config.match_unit.enabled) v.push_back(c.name);
  }
  return v;
}

/// gtest's name for a parameterised test: configuration names without '-'.
inline std::string test_name(const std::string& configuration) {
  std::string s = configuration;
  for (char& c : s) c = c == '-' ? '_' : c;
  return s;
}

/// A configuration's RTL, or its gate-level netlist: the parameter of the tests that run on both.
/// They instantiate the RTL as Configurations/..., the netlists as GateLevel/... (the prefix that
/// tests/rtl/CMakeLists.txt labels gate).
struct Model {
  std::string configuration;
  bool gate_level = false;
};

inline void PrintTo(const Model& m, std::ostream* os) {
  *os << m.configuration << (m.gate_level ? " (gate level)" : " (RTL)");
}

/// Every built configuration's RTL, or every gate-level netlist the build has.
inline std::vector<Model> models(bool gate_level) {
  std::vector<Model> v;
  // The call-by-call suites: the whole-match configuration has its own (rtl_match_unit_test).
  for (const std::string& n :
       gate_level ? gate_level_configurations() : configuration_names(false)) {
    v.push_back({n, gate_level});
  }
  return v;
}

/// The bus options of the RTL, or of the configuration's gate-level netlist.
inline RtlBusOptions options(bool gate_level) {
  RtlBusOptions o;
  o.gate_level = gate_level;
  return o;
}

/// The C++ model and the RTL of one configuration side by side, their system memories of the
/// same size.
struct ModelAndRtl {
  accel::AcceleratorModel model;
  RtlBus rtl;
  ModelAndRtl(const accel::AcceleratorConfig& c, const RtlBusOptions& o) : model(c), rtl(c, o) {
    model.system_memory() = accel::SystemMemory(o.memory.size);
  }
  void write(std::uint32_t a, std::uint32_t v) {
    model.write_register(a, v);
    rtl.write_register(a, v);
  }
  void put(std::uint64_t address, std::span<const std::uint8_t> bytes) {
    model.write_system_memory(address, bytes);
    rtl.write_system_memory(address, bytes);
  }
  /// A channel's buffer in system memory: its address and length registers.
  void set_buffer(accel::StreamChannel ch, std::uint64_t address, std::uint64_t length) {
    write(accel::reg::addr_lo(ch), static_cast<std::uint32_t>(address));
    write(accel::reg::addr_hi(ch), static_cast<std::uint32_t>(address >> 32));
    write(accel::reg::length(ch), static_cast<std::uint32_t>(length));
  }
};

inline std::uint64_t cycles(accel::AcceleratorBus& bus) {
  return bus.read_register(accel::reg::kCyclesLo) |
         (std::uint64_t{bus.read_register(accel::reg::kCyclesHi)} << 32);
}

/// Named register values read from one side.
using NamedRegisters = std::vector<std::pair<std::string, std::uint32_t>>;

/// The first register whose values differ, then CYCLES, as a message; empty when all are equal.
inline std::string first_difference(const NamedRegisters& model, const NamedRegisters& rtl,
                                    accel::AcceleratorBus& model_bus,
                                    accel::AcceleratorBus& rtl_bus) {
  for (std::size_t k = 0; k < model.size() && k < rtl.size(); ++k) {
    if (model[k].second != rtl[k].second) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: model 0x%08x, RTL 0x%08x", model[k].first.c_str(),
                    model[k].second, rtl[k].second);
      return buf;
    }
  }
  const std::uint64_t mc = cycles(model_bus), rc = cycles(rtl_bus);
  if (mc != rc) return "CYCLES: model " + std::to_string(mc) + ", RTL " + std::to_string(rc);
  return "";
}

/// SCORE and the twenty result words.
inline std::vector<std::uint32_t> results(accel::AcceleratorBus& bus) {
  std::vector<std::uint32_t> v{bus.read_register(accel::reg::kScoreLo)};
  for (std::uint32_t a = accel::reg::kResults; a < accel::reg::kResults + 80; a += 4) {
    v.push_back(bus.read_register(a));
  }
  return v;
}

}  // namespace nlocsm::rtlsim::rtltest
