// SPDX-License-Identifier: MIT
// The stop-signal convention (mocap/program/stop_signals.hpp), in forked children so that handlers and
// _exit() cannot touch the test process: a first stop signal is a request, a second exits at once, SIGHUP
// stops a client but is only counted for mocapd.
#include "mocap/program/stop_signals.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include "mocap/program/exit_codes.hpp"

namespace mocap::program {
namespace {

/// Runs `body` in a child and returns its exit status (or -signal).
template <class Body>
int in_child(Body body) {
  const pid_t pid = fork();
  if (pid == 0) _exit(body());
  int raw = 0;
  waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw);
}

/// 0 if stop_fd() is readable at once.
int fd_woken() {
  pollfd fd{stop_fd(), POLLIN, 0};
  return poll(&fd, 1, 0) == 1 ? 0 : 1;
}

TEST(StopSignals, AFirstSignalIsAStopRequestThatWakesTheFd) {
  for (const int signal : {SIGINT, SIGTERM, SIGQUIT, SIGHUP}) {
    EXPECT_EQ(in_child([signal] {
                install_stop_signals();
                if (stop_requested() || fd_woken() == 0) return 10;
                raise(signal);
                if (!stop_requested()) return 11;
                return fd_woken();
              }),
              0)
        << "signal " << signal;
  }
}

TEST(StopSignals, ASecondSignalExitsAtOnceWith128PlusItsNumber) {
  EXPECT_EQ(in_child([] {
              install_stop_signals();
              raise(SIGTERM);
              raise(SIGINT);
              return 0;  // not reached
            }),
            kExitSignalBase + SIGINT);
  // A client that stops by itself (e.g. --count reached) and is then interrupted during its drain.
  EXPECT_EQ(in_child([] {
              install_stop_signals();
              request_stop();
              raise(SIGTERM);
              return 0;
            }),
            kExitSignalBase + SIGTERM);
}

TEST(StopSignals, MocapdCountsSighupAndKeepsRunning) {
  EXPECT_EQ(in_child([] {
              install_stop_signals(HangupAction::kRecord);
              raise(SIGHUP);
              raise(SIGHUP);
              if (stop_requested()) return 10;
              if (hangups() != 2) return 11;
              if (fd_woken() != 0) return 12;
              drain_stop_fd();
              if (fd_woken() == 0) return 13;
              raise(SIGTERM);  // still a stop, and the first one
              return stop_requested() ? 0 : 14;
            }),
            0);
}

}  // namespace
}  // namespace mocap::program
