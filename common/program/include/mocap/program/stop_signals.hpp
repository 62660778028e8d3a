// SPDX-License-Identifier: MIT
// One signal convention for every mocap program. SIGINT, SIGTERM and SIGQUIT ask for a stop: the program
// drains what it holds (delivers, writes, acknowledges) and exits 0. A second such signal during the drain
// exits at once with 128 + its number. SIGHUP stops a client the same way (its terminal went away); mocapd
// reloads its configuration and keeps running. The handler only touches an atomic and a self-pipe, so loops
// can wait on stop_fd() with poll() as well as check stop_requested().
#pragma once

#include <cstdint>

namespace mocap::program {

enum class HangupAction {
  kStop,    ///< clients: SIGHUP is one more stop signal
  kRecord,  ///< mocapd: SIGHUP is counted (hangups()) and wakes stop_fd(); mocapd reloads its configuration
};

/// Installs the handlers; call once, early in main.
void install_stop_signals(HangupAction hangup = HangupAction::kStop);
/// True once a stop signal arrived (or request_stop() was called).
[[nodiscard]] bool stop_requested();
/// Asks for a stop as a signal would (e.g. a client that reached its --count); async-signal-safe.
void request_stop();
/// SIGHUPs received under HangupAction::kRecord.
[[nodiscard]] std::uint64_t hangups();
/// Readable after every stop signal or recorded SIGHUP (one byte each): poll() it to wake up at once.
/// Read it empty with drain_stop_fd().
[[nodiscard]] int stop_fd();
void drain_stop_fd();

}  // namespace mocap::program
