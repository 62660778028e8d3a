#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Measures how soon a viewer (mocap-echo on mocap/v3/status) sees a restarted mocapd's first status, from
the moment the new daemon is started, after a SIGTERM and after a SIGKILL of the one before; and when the
daemon said "running". Not a test: the figures depend on the machine and its load
(docs/results/2026-12-restart-status.md quotes them).

Usage: tests/dds/measure_restart_status.py BUILD_DIR [--domain N] [--restarts N]
"""
import argparse
import os
import signal
import statistics
import subprocess
import tempfile
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(REPO, "config", "full_body.yaml")


class Lines:
    """A process's output lines with the monotonic time each arrived."""

    def __init__(self, argv, log=None):
        self.proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.lines = []
        self.lock = threading.Lock()
        self.log = log
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            with self.lock:
                self.lines.append((time.monotonic(), line.rstrip("\n")))
            if self.log:
                self.log.write(line)

    def first_after(self, t0, prefix, timeout_s):
        """Seconds from t0 to the first line starting with `prefix` that arrived after t0; None on timeout."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with self.lock:
                for t, line in self.lines:
                    if t > t0 and prefix in line:
                        return t - t0
            time.sleep(0.002)
        return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("build")
    parser.add_argument("--domain", type=int, default=205)
    parser.add_argument("--restarts", type=int, default=5, help="of each kind (SIGTERM, SIGKILL)")
    args = parser.parse_args()
    mocapd = os.path.join(args.build, "server", "mocapd")
    echo = os.path.join(args.build, "clients", "echo", "mocap-echo")
    work = tempfile.mkdtemp(prefix="mocap-restart-")
    viewer = Lines([echo, "--config", CONFIG, "--domain", str(args.domain), "--topic", "status"])

    def start():
        t0 = time.monotonic()
        daemon = Lines([mocapd, "--config", CONFIG, "--domain", str(args.domain), "--calibration-file",
                        os.path.join(work, "calibration.yaml")], open(os.path.join(work, "mocapd.log"), "a"))
        running = daemon.first_after(t0, "running:", 10.0)
        status = viewer.first_after(t0, "status ", 10.0)
        return daemon, running, status

    daemon, running, status = start()
    print("first start: running after %s s, viewer's first status after %s s" % (running, status))
    results = {}
    try:
        for kind in (signal.SIGTERM, signal.SIGKILL):
            name = signal.Signals(kind).name
            for i in range(args.restarts):
                daemon.proc.send_signal(kind)
                daemon.proc.wait(timeout=15)
                daemon, running, status = start()
                results.setdefault(name, []).append(status)
                print("restart %d after %s: running after %.2f s, viewer's first status after %s" %
                      (i + 1, name, running or -1.0, "%.2f s" % status if status is not None else "none in 10 s"))
    finally:
        daemon.proc.send_signal(signal.SIGTERM)
        daemon.proc.wait(timeout=15)
        viewer.proc.send_signal(signal.SIGTERM)
        viewer.proc.wait(timeout=15)
    for name, times in results.items():
        seen = [t for t in times if t is not None]
        print("%s: %d of %d statuses within 10 s; median %s s, max %s s" %
              (name, len(seen), len(times), "%.2f" % statistics.median(seen) if seen else "-",
               "%.2f" % max(seen) if seen else "-"))


if __name__ == "__main__":
    main()
