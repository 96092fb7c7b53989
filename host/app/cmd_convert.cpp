// `volrender convert IN OUT`: placeholder registration, replaced by the formats work.
#include "app/commands.h"

namespace vr::app {
void add_convert_command(CLI::App&) {}
}  // namespace vr::app
