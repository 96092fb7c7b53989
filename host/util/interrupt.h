// Ctrl-C handling for long renders: the first SIGINT sets a flag that the tile loop checks
// between launches, so the program stops cleanly (no partial output); a second one kills.
#pragma once

namespace vr {

void install_interrupt_handler();
bool interrupt_requested() noexcept;
void throw_if_interrupted();  // throws vr::Error(kExitInterrupted)

}  // namespace vr
