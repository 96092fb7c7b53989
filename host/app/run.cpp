#include "app/run.h"

#include <new>

#include "app/options.h"
#include "cl/check.h"
#include "util/error.h"

namespace vr::app {

Outcome run_command_line(CLI::App& app, int argc, char** argv) {
  // Every floating-point option of every command must be finite (options.h), whichever entry
  // point registered the commands.
  require_finite_numbers(app);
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
    // Anything else is a bug or a failing library, never the user's input: exit 70, so that a
    // script can tell it from `compare`'s exit 1 (out of tolerance).
    return {kExitInternal, std::string("volrender: internal error: ") + e.what()};
  } catch (...) {
    return {kExitInternal, "volrender: internal error: unknown exception"};
  }
  return {kExitOk, {}};
}

}  // namespace vr::app
