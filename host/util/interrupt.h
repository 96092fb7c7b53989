// Ctrl-C handling for long renders: the first SIGINT sets a flag that the tile loop checks
// between launches, so the program stops cleanly (no partial output); a second one kills.
#pragma once

namespace vr {

void install_interrupt_handler();
bool interrupt_requested() noexcept;
void throw_if_interrupted();  // throws vr::Error(kExitInterrupted)

// A program that embeds the renderer and owns SIGINT itself (the Python module: Python's handler
// only trips a flag that its own code checks) registers a poll here; throw_if_interrupted() calls
// it and stops when it returns true. nullptr removes it.
using InterruptPoll = bool (*)();
void set_interrupt_poll(InterruptPoll poll) noexcept;

}  // namespace vr
