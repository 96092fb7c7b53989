// Subcommands of the volrender executable. Each registers itself on the app and runs through
// its callback; errors propagate as vr::Error to main()'s catch ladder.
#pragma once
#include <CLI/CLI.hpp>

namespace vr::app {

void add_devices_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_slice_command(CLI::App& app);
void add_convert_command(CLI::App& app);  // host/app/cmd_convert.cpp
void add_render_command(CLI::App& app);   // host/app/cmd_render.cpp
void add_compare_command(CLI::App& app);  // host/app/cmd_render.cpp
void add_bench_command(CLI::App& app);    // host/app/cmd_bench.cpp
void add_diff_command(CLI::App& app);     // host/app/cmd_tools.cpp
void add_montage_command(CLI::App& app);  // host/app/cmd_tools.cpp
void add_simulate_command(CLI::App& app); // host/app/cmd_simulate.cpp

}  // namespace vr::app
