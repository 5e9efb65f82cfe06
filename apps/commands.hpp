#pragma once
// Subcommands of the nlocsm command line: each registers its options and runs.

#include <CLI/CLI.hpp>

namespace nlocsm::app {

/// Adds the subcommand to `app`; its callback stores the exit status in `exit_code`.
void add_match_command(CLI::App& app, int& exit_code);
void add_demo_command(CLI::App& app, int& exit_code);
void add_accel_command(CLI::App& app, int& exit_code);

}  // namespace nlocsm::app
