// SPDX-License-Identifier: MIT
#include "mocap/program/stop_signals.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>

#include "mocap/program/exit_codes.hpp"

namespace mocap::program {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<std::uint64_t> g_hangups{0};
std::atomic<bool> g_hangup_stops{true};
int g_pipe[2] = {-1, -1};

void wake() {
  const char byte = 1;
  // A full pipe already holds a wake-up: a short write loses nothing.
  if (g_pipe[1] < 0) return;
  [[maybe_unused]] const auto n = write(g_pipe[1], &byte, 1);
}

extern "C" void on_signal(int signal) {
  if (signal == SIGHUP && !g_hangup_stops.load()) {
    g_hangups.fetch_add(1);
    wake();
    return;
  }
  // The first stop signal starts the drain; a second one means "now".
  if (g_stop.exchange(true)) _exit(kExitSignalBase + signal);
  wake();
}

}  // namespace

void install_stop_signals(HangupAction hangup) {
  g_hangup_stops.store(hangup == HangupAction::kStop);
  if (g_pipe[0] < 0 && pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) g_pipe[0] = g_pipe[1] = -1;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGQUIT, SIGHUP}) sigaction(signal, &action, nullptr);
}

bool stop_requested() { return g_stop.load(); }

void request_stop() {
  g_stop.store(true);
  wake();
}

std::uint64_t hangups() { return g_hangups.load(); }

int stop_fd() { return g_pipe[0]; }

void drain_stop_fd() {
  char buffer[64];
  while (g_pipe[0] >= 0 && read(g_pipe[0], buffer, sizeof buffer) > 0) {
  }
}

}  // namespace mocap::program
