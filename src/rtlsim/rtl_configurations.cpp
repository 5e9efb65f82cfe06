#include "nlocsm/rtlsim/rtl_configurations.hpp"

#include <sstream>
#include <stdexcept>

#include "nlocsm/accel/pipeline_timing.hpp"

#include "rtl_gate_models.inc"
#include "rtl_models.inc"

namespace nlocsm::rtlsim {
namespace {

constexpr std::array<int, 5> kRtlStageCycles{3, 6, 5, 3, 6};

// "A=1,B=2" over the defaults.
RtlParameters parse_overrides(const std::string& text) {
  RtlParameters p = *rtl_parameters(accel::AcceleratorConfig{});
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::logic_error("bad RTL parameter '" + item + "'");
    const std::string name = item.substr(0, eq);
    if (!p.count(name)) throw std::logic_error("unknown RTL parameter '" + name + "'");
    p[name] = std::stol(item.substr(eq + 1));
  }
  return p;
}

void fetch_config_of(const RtlParameters& p, accel::FetchConfig& f) {
  f.read_master = p.at("READ_MASTER") != 0;
  f.data_bits = static_cast<int>(p.at("M_AXI_DATA_W"));
  f.address_bits = static_cast<int>(p.at("M_AXI_ADDR_W"));
  f.max_burst = static_cast<int>(p.at("M_AXI_MAX_BURST"));
}

accel::AcceleratorConfig config_of(const RtlParameters& p) {
  accel::AcceleratorConfig c;
  accel::DatapathConfig& d = c.datapath;
  fetch_config_of(p, c.fetch);
  d.sincos_bits = static_cast<int>(p.at("SINCOS_BITS"));
  d.cordic_iterations = static_cast<int>(p.at("CORDIC_ITERATIONS"));
  d.angle_frac = static_cast<int>(p.at("ANGLE_FRAC"));
  d.coordinate_int = static_cast<int>(p.at("COORD_INT"));
  d.coordinate_frac = static_cast<int>(p.at("COORD_FRAC"));
  d.value_int = static_cast<int>(p.at("VALUE_INT"));
  d.weight_frac = static_cast<int>(p.at("WEIGHT_FRAC"));
  d.value_frac = static_cast<int>(p.at("VALUE_FRAC"));
  d.gradient_frac = static_cast<int>(p.at("GRADIENT_FRAC"));
  d.residual_frac = static_cast<int>(p.at("RESIDUAL_FRAC"));
  d.jacobian_int = static_cast<int>(p.at("JACOBIAN_INT"));
  d.jacobian_frac = static_cast<int>(p.at("JACOBIAN_FRAC"));
  d.accumulator_int = static_cast<int>(p.at("ACCUMULATOR_INT"));
  d.accumulator_frac = static_cast<int>(p.at("ACCUMULATOR_FRAC"));
  c.memory.map_bytes = static_cast<std::uint32_t>(p.at("MAP_BYTES"));
  c.memory.scan_points = static_cast<std::uint32_t>(p.at("SCAN_POINTS"));
  c.timing.initiation_interval = static_cast<int>(p.at("INITIATION_INTERVAL"));
  c.timing.registered_products = p.at("REGISTERED_PRODUCTS") != 0;
  accel::MatchUnitConfig& m = c.match_unit;
  m.enabled = p.at("MATCH_UNIT") != 0;
  m.search_lanes = static_cast<int>(p.at("SEARCH_LANES"));
  m.search_banks = static_cast<int>(p.at("SEARCH_BANKS"));
  m.fine_lanes = static_cast<int>(p.at("FINE_LANES"));
  m.pooled_bytes = static_cast<std::uint32_t>(p.at("POOL_BYTES"));
  m.solve_entry_bits = static_cast<int>(p.at("SOLVE_ENTRY_W"));
  m.solve_rhs_bits = static_cast<int>(p.at("SOLVE_RHS_W"));
  return c;
}

// A built configuration: its name and the top's parameters it overrides.
RtlConfiguration configuration(const char* name, const char* overrides) {
  const RtlParameters p = parse_overrides(overrides);
  return {name, p, config_of(p)};
}

}  // namespace

std::optional<RtlParameters> rtl_parameters(const accel::AcceleratorConfig& config) {
  const accel::DatapathConfig& d = config.datapath;
  const accel::TimingConfig& t = config.timing;
  // The RTL's units take the paper's stage clocks, plus kRegisteredProductCycles with
  // registered products in the pipelined datapath (accel::stage_clocks); nlocsm_accel checks
  // at elaboration that its pipeline latencies are these sums.
  if (t.stage_cycles != kRtlStageCycles || t.initiation_interval < 0) return std::nullopt;
  const int interval = accel::effective_interval(t);
  if (interval != 1 && interval < 6) return std::nullopt;
  // The match unit (configuration wide) replaces the pipelined datapath with registered
  // products; its RTL has no read master. Without it its parameters keep the top's defaults.
  const accel::MatchUnitConfig& m = config.match_unit;
  if (m.enabled && (interval != 1 || !t.registered_products || config.fetch.read_master)) {
    return std::nullopt;
  }
  const accel::MatchUnitConfig um = m.enabled ? m : accel::MatchUnitConfig{};
  // Without a read master the M_AXI_* parameters keep the top's defaults.
  const accel::FetchConfig& f = config.fetch.read_master ? config.fetch : accel::FetchConfig{};
  return RtlParameters{{"SINCOS_BITS", d.sincos_bits},
                       {"CORDIC_ITERATIONS", d.cordic_iterations},
                       {"ANGLE_FRAC", d.angle_bits()},
                       {"COORD_INT", d.coordinate_int},
                       {"COORD_FRAC", d.coordinate_frac},
                       {"VALUE_INT", d.value_int},
                       {"WEIGHT_FRAC", d.weight_frac},
                       {"VALUE_FRAC", d.value_frac},
                       {"GRADIENT_FRAC", d.gradient_frac},
                       {"RESIDUAL_FRAC", d.residual_frac},
                       {"JACOBIAN_INT", d.jacobian_int},
                       {"JACOBIAN_FRAC", d.jacobian_frac},
                       {"ACCUMULATOR_INT", d.accumulator_int},
                       {"ACCUMULATOR_FRAC", d.accumulator_frac},
                       {"MAP_BYTES", static_cast<long>(config.memory.map_bytes)},
                       {"SCAN_POINTS", static_cast<long>(config.memory.scan_points)},
                       {"INITIATION_INTERVAL", interval},
                       {"REGISTERED_PRODUCTS", t.registered_products ? 1 : 0},
                       {"READ_MASTER", f.read_master ? 1 : 0},
                       {"M_AXI_DATA_W", f.data_bits},
                       {"M_AXI_ADDR_W", f.address_bits},
                       {"M_AXI_MAX_BURST", f.max_burst},
                       {"MATCH_UNIT", m.enabled ? 1 : 0},
                       {"SEARCH_LANES", um.search_lanes},
                       {"SEARCH_BANKS", um.search_banks},
                       {"FINE_LANES", um.fine_lanes},
                       {"POOL_BYTES", static_cast<long>(um.pooled_bytes)},
                       {"SOLVE_ENTRY_W", um.solve_entry_bits},
                       {"SOLVE_RHS_W", um.solve_rhs_bits}};
}

const std::vector<RtlConfiguration>& rtl_configurations() {
  static const std::vector<RtlConfiguration> all = {
#define NLOCSM_ADD_CONFIGURATION(ident, name, overrides) configuration(name, overrides),
      NLOCSM_RTL_MODELS(NLOCSM_ADD_CONFIGURATION)
#undef NLOCSM_ADD_CONFIGURATION
  };
  return all;
}

const std::vector<std::string>& gate_level_configurations() {
  static const std::vector<std::string> all = {
#define NLOCSM_ADD_GATE_MODEL(ident, name) name,
      NLOCSM_GATE_MODELS(NLOCSM_ADD_GATE_MODEL)
#undef NLOCSM_ADD_GATE_MODEL
  };
  return all;
}

const RtlConfiguration* find_rtl_configuration(const accel::AcceleratorConfig& config) {
  const auto wanted = rtl_parameters(config);
  if (!wanted) return nullptr;
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (c.parameters == *wanted) return &c;
  }
  return nullptr;
}

std::string describe_rtl_configurations() {
  const RtlParameters defaults = *rtl_parameters(accel::AcceleratorConfig{});
  std::string s;
  for (const RtlConfiguration& c : rtl_configurations()) {
    if (!s.empty()) s += ", ";
    s += c.name;
    std::string diff;
    for (const auto& [k, v] : c.parameters) {
      if (defaults.at(k) == v) continue;
      diff += (diff.empty() ? "" : ",") + k + "=" + std::to_string(v);
    }
    s += " (" + (diff.empty() ? std::string("the paper's parameters") : diff) + ")";
  }
  return s;
}

}  // namespace nlocsm::rtlsim
