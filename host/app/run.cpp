#include "app/run.h"

#include <new>

#include "cl/error.h"
#include "util/error.h"

namespace vr::app {

Outcome run_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return {app.exit(e), {}};  // --help, --help-all, --version (CallForHelp derives from Success)
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes are overridden: every usage error is exit 2 with one line.
    return {kExitBadInput, std::string("volrender: usage error: ") + e.what() + " (see --help)"};
  } catch (const cl::BuildError& e) {
    return {e.exit_code(), std::string("volrender: error: ") + e.what() + "\n--- build log ---\n" + e.log() +
                               "\n--- end of build log ---"};
  } catch (const Error& e) {
    return {e.exit_code(), std::string("volrender: error: ") + e.what()};
  } catch (const std::bad_alloc&) {
    return {kExitDeviceLimit, "volrender: error: out of host memory"};
  } catch (const std::exception& e) {
    return {kExitFailure, std::string("volrender: error: ") + e.what()};
  }
  return {kExitOk, {}};
}

}  // namespace vr::app
