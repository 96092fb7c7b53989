// volrender: command-line entry point. run_command_line (app/run.h) maps every failure to a single
// line on stderr and a documented exit code (docs/usage.md "Exit codes"); kernel build errors add their log.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/run.h"

int main(int argc, char** argv) {
  CLI::App app{"volrender: OpenCL volume ray-caster with a scalar C++ reference", "volrender"};
  app.set_version_flag("--version", std::string("volrender ") + VOLRENDER_VERSION);
  app.require_subcommand(1);
  vr::app::add_devices_command(app);
  vr::app::add_info_command(app);
  vr::app::add_slice_command(app);
  vr::app::add_convert_command(app);
  vr::app::add_render_command(app);
  vr::app::add_compare_command(app);
  vr::app::add_check_command(app);
  vr::app::add_bench_command(app);
  vr::app::add_diff_command(app);
  vr::app::add_montage_command(app);
  vr::app::add_simulate_command(app);
  const vr::app::Outcome outcome = vr::app::run_command_line(app, argc, argv);
  if (!outcome.message.empty()) std::fprintf(stderr, "%s\n", outcome.message.c_str());
  return outcome.exit_code;
}
