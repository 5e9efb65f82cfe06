// The accelerator engine that --engine names, for the commands that offer one.

#include <stdexcept>

#include "commands.hpp"
#ifdef NLOCSM_HAVE_RTL
#include "nlocsm/rtlsim/rtl_bus.hpp"
#endif

namespace nlocsm::app {

std::unique_ptr<accel::FixedPointEngine> make_accelerator_engine(
    const std::string& engine, const accel::AcceleratorConfig& config, const std::string& trace) {
  if (engine == "fixed") {
    if (!trace.empty()) throw std::runtime_error("--trace needs --engine rtl");
    return std::make_unique<accel::FixedPointEngine>(config);
  }
  if (engine != "rtl") throw std::invalid_argument("unknown accelerator engine '" + engine + "'");
#ifdef NLOCSM_HAVE_RTL
  rtlsim::RtlBusOptions options;
  options.trace_path = trace;
  return std::make_unique<accel::FixedPointEngine>(
      std::make_unique<rtlsim::RtlBus>(config, options), config);
#else
  throw std::runtime_error(
      "--engine rtl: this build has no RTL simulation (verilator was not found when it was "
      "configured; scripts/install-deps.sh installs it)");
#endif
}

}  // namespace nlocsm::app
