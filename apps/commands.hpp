#pragma once
// Subcommands of the nlocsm command line: each registers its options and runs.

#include <CLI/CLI.hpp>

#include "nlocsm/accel/accelerator_config.hpp"

namespace nlocsm::app {

/// Adds the subcommand to `app`; its callback stores the exit status in `exit_code`.
void add_match_command(CLI::App& app, int& exit_code);
void add_demo_command(CLI::App& app, int& exit_code);
void add_accel_command(CLI::App& app, int& exit_code);
/// --frac-bits, --sincos-bits, --cordic-iterations, --initiation-interval, --clock-mhz,
/// --power-w into `config` (which must outlive parsing).
void add_accelerator_options(CLI::App& cmd, accel::AcceleratorConfig& config);

}  // namespace nlocsm::app
