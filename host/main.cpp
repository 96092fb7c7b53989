// volrender: command-line entry point. One catch ladder maps every failure to a single line on
// stderr and a documented exit code (README "Exit codes"); kernel build errors add their log.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "cl/error.h"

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
  vr::app::add_bench_command(app);
  vr::app::add_diff_command(app);
  vr::app::add_montage_command(app);
  vr::app::add_simulate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --help-all, --version (CallForHelp derives from Success)
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes are overridden: every usage error is exit 2 with one line.
    std::fprintf(stderr, "volrender: usage error: %s (see --help)\n", e.what());
    return vr::kExitBadInput;
  } catch (const vr::cl::BuildError& e) {
    std::fprintf(stderr, "volrender: error: %s\n--- build log ---\n%s\n--- end of build log ---\n", e.what(),
                 e.log().c_str());
    return e.exit_code();
  } catch (const vr::Error& e) {
    std::fprintf(stderr, "volrender: error: %s\n", e.what());
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "volrender: error: out of host memory\n");
    return vr::kExitDeviceLimit;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "volrender: error: %s\n", e.what());
    return vr::kExitFailure;
  }
  return vr::kExitOk;
}
