// SPDX-License-Identifier: MIT
// Launching the built executables from tests: output to files, a deadline on every wait, and the child
// always killed when the test ends early (the destructor) or dies (the parent-death signal), so a failing
// test leaves no process behind.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace mocap::test {

class ChildProcess {
 public:
  /// Starts `argv[0]` with stdout and stderr going to `log` (both, interleaved).
  ChildProcess(std::vector<std::string> argv, const std::filesystem::path& log) : log_(log) {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      // A test process that dies without its destructors (a sanitizer's abort, a crash, ctest's timeout
      // kill) must not leave mocapd serving its domain to the next tests: SIGTERM when the parent goes,
      // so the child still removes its /dev/shm files. (Tied to the forking thread; tests fork from
      // their main thread.)
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      execv(args[0], args.data());
      _exit(127);
    }
  }
  /// SIGTERM first, so a Fast DDS process can remove its /dev/shm files; SIGKILL if that is not enough.
  ~ChildProcess() {
    if (!running()) return;
    kill(pid_, SIGTERM);
    if (!wait(std::chrono::seconds(3))) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] bool running() const { return pid_ > 0 && !status_; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const {
    if (pid_ > 0 && !status_) kill(pid_, sig);
  }

  /// The exit code, or nullopt on timeout (or death by a signal: -signal).
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int raw = 0;
      const pid_t r = waitpid(pid_, &raw, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return status_;
  }

  [[nodiscard]] std::string output() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// How a program run to its end went: its exit code (empty if it was still running at the timeout) and what
/// it printed.
struct RunResult {
  std::optional<int> exit_code;
  std::string output;
};

/// Runs `argv` until it exits or `timeout` passes, its output in a log of the temporary folder named after
/// `tag`, removed afterwards.
inline RunResult run_to_end(const std::vector<std::string>& argv, const std::string& tag,
                            std::chrono::seconds timeout) {
  const auto log = std::filesystem::temp_directory_path() / (tag + "-" + std::to_string(getpid()) + ".log");
  ChildProcess process(argv, log);
  RunResult r{process.wait(timeout), process.output()};
  std::filesystem::remove(log);
  return r;
}

/// Polls `done` every 10 ms until it holds (true) or `timeout` has passed (false): the one way tests wait
/// for a condition instead of sleeping.
inline bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// Waits until `path` exists; false on timeout.
inline bool wait_for_file(const std::filesystem::path& path, std::chrono::milliseconds timeout) {
  return wait_until([&] { return std::filesystem::exists(path); }, timeout);
}

/// Waits until `process`'s output holds `text`; false on timeout.
inline bool wait_for_output(const ChildProcess& process, const std::string& text,
                            std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  return wait_until([&] { return process.output().find(text) != std::string::npos; }, timeout);
}

/// Fast DDS shared-memory files in /dev/shm.
inline std::set<std::string> fastdds_shm_files() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const auto name = e.path().filename().string();
    if (name.find("fastrtps_") != std::string::npos) out.insert(name);
  }
  return out;
}

/// The DDS port (7400 + 250 × domain + offset) a Fast DDS port file is named after, or -1.
inline int shm_port_of(const std::string& name) {
  const auto pos = name.find("fastrtps_port");
  if (pos == std::string::npos) return -1;
  return std::atoi(name.c_str() + pos + 13);
}

/// Port files of `domain` (fastrtps_port*, their lock files and mutexes) that appeared since `before`
/// and that no live process has mapped or open. Only files named after this domain's ports count, since
/// tests in other domains may be running at the same time.
inline std::vector<std::string> unheld_shm_files(const std::set<std::string>& before, int domain) {
  const int first_port = 7400 + 250 * domain;
  std::set<std::string> candidates;
  for (const auto& f : fastdds_shm_files()) {
    const int port = shm_port_of(f);
    if (!before.contains(f) && port >= first_port && port < first_port + 250) candidates.insert(f);
  }
  std::error_code ec;
  for (const auto& proc : std::filesystem::directory_iterator("/proc", ec)) {
    if (candidates.empty()) break;
    std::ifstream maps(proc.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      if (const auto pos = line.find("/dev/shm/"); pos != std::string::npos)
        candidates.erase(line.substr(pos + 9));
    }
    for (const auto& fd : std::filesystem::directory_iterator(proc.path() / "fd", ec)) {
      const auto target = std::filesystem::read_symlink(fd.path(), ec).string();
      if (target.starts_with("/dev/shm/")) candidates.erase(target.substr(9));
    }
  }
  return {candidates.begin(), candidates.end()};
}

/// Whether `name` is a port's named mutex (sem.fastrtps_portN_mutex) whose port segment is gone. Fast DDS
/// 2.9 makes that mutex before it looks for the segment, whoever opens the port, and on its zombie and
/// failed-health paths removes the segment alone (SharedMemGlobal::open_port_internal), so a writer racing
/// a closing reader can leave one under load. A process that did not close its port leaves the segment.
inline bool is_lone_port_mutex(const std::string& name) {
  const std::string prefix = "sem.";
  const std::string suffix = "_mutex";
  if (!name.starts_with(prefix + "fastrtps_port") || !name.ends_with(suffix)) return false;
  const auto segment = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  return !std::filesystem::exists(std::filesystem::path("/dev/shm") / segment);
}

/// Port files of `domain` that our processes left behind since `before`: unheld files but lone port
/// mutexes.
inline std::vector<std::string> shm_leftovers(const std::set<std::string>& before, int domain) {
  auto files = unheld_shm_files(before, domain);
  std::erase_if(files, is_lone_port_mutex);
  return files;
}

/// Removes files found by unheld_shm_files, so that one failing test does not litter /dev/shm.
inline void remove_shm_files(const std::vector<std::string>& names) {
  std::error_code ec;
  for (const auto& name : names) std::filesystem::remove(std::filesystem::path("/dev/shm") / name, ec);
}

/// For a test that kills a process with SIGKILL, which cannot remove its port files: removes, when it ends,
/// the files of `domain` that appeared since it was made and that no process has open. Made before the
/// test's participants, it ends after them: a live participant maps the killed one's segments, which
/// would otherwise stay behind without their lock files.
class ShmLeftoversRemoval {
 public:
  explicit ShmLeftoversRemoval(int domain) : domain_(domain), before_(fastdds_shm_files()) {}
  ~ShmLeftoversRemoval() { remove_shm_files(unheld_shm_files(before_, domain_)); }
  ShmLeftoversRemoval(const ShmLeftoversRemoval&) = delete;
  ShmLeftoversRemoval& operator=(const ShmLeftoversRemoval&) = delete;

 private:
  int domain_;
  std::set<std::string> before_;
};

/// Fails the test if our processes left port files of `domain` in /dev/shm since `before`, and removes them.
inline void expect_no_shm_leftovers(const std::set<std::string>& before, int domain) {
  EXPECT_EQ(shm_leftovers(before, domain), std::vector<std::string>{}) << "fastrtps_* files left in /dev/shm";
  remove_shm_files(unheld_shm_files(before, domain));
}

}  // namespace mocap::test
