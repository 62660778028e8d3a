#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""ctest Blender.ImportsARecordedWalk (label "blender"): a take recorded between real processes, imported by
Blender's own BVH importer (issue 25, item 4). Stdlib only.

  blender_take_test.py --mocapd EXE --sim EXE --record EXE --config full_body.yaml --check blender_check.py

mocap-sim --move straight (20 m, at 4 x real time) feeds mocapd, calibrated with the simulator's own
mountings and the root moved by the feet, as tests/clients/walk_chain_test.cpp does; mocap-record --take
records it twice, `--up y` and `--up z`. blender_check.py then imports each BVH in headless Blender (the Y-up
one with the importer's default axes, the Z-up one with Forward -X, Up Z) and judges the armature and action
against the take's CSV; and, so that no check passes by being unable to fail, it runs again on copies of the
take broken in one way each, every one of which must fail on the check named.

MOCAP_TEST_DOMAIN is the DDS domain (ctest sets it from tests/test_domains.cmake), MOCAP_BLENDER the blender
to use (default: blender on PATH). Exit codes: 0 passed, 1 failed, 77 skipped (no blender here; never under
CI=true, where a missing blender fails). The scratch folder stays when the test fails.
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

WARMUP_S = 8.0  # the filters settle while the actor stands in the N-pose
DURATION_S = WARMUP_S + 2.0 + 26.0  # standing, the 20 m walk (24.5 s), standing
SPEED = 4  # x real time; the BVH is on the sensors' clock, so the pace changes only how many frames arrive
FPS = 60  # the BVH's frames per second (mocap-record --fps)
IDLE_S = 3.0  # the recorders stop once mocapd has sent nothing for this long: the walk is over
SLOWDOWN = int(os.environ.get("MOCAP_SANITIZER_SLOWDOWN", "1"))

children = []


def log(message):
    print("blender take test: %s" % message, flush=True)


class Failure(Exception):
    pass


def unavailable(why):
    if os.environ.get("CI") == "true":
        log("FAIL: %s (CI=true)" % why)
        sys.exit(1)
    log("SKIPPED: %s" % why)
    sys.exit(77)


def start(name, argv, work):
    log_path = os.path.join(work, name + ".log")
    with open(log_path, "wb") as out:
        p = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    p.name, p.log_path = name, log_path
    children.append(p)
    return p


def output(p):
    with open(p.log_path, encoding="utf-8", errors="replace") as f:
        return f.read()


def finish(p, seconds):
    """p's exit code once it has exited; fails after `seconds`."""
    try:
        return p.wait(timeout=seconds * SLOWDOWN)
    except subprocess.TimeoutExpired:
        raise Failure("%s did not exit within %g s:\n%s" % (p.name, seconds * SLOWDOWN, output(p)))


def wait_until(what, condition, seconds, watched=()):
    deadline = time.monotonic() + seconds * SLOWDOWN
    while not condition():
        for p in watched:
            if p.poll() is not None:
                raise Failure("%s exited (%d) before %s:\n%s" % (p.name, p.returncode, what, output(p)))
        if time.monotonic() > deadline:
            raise Failure("%s: not within %g s" % (what, seconds * SLOWDOWN))
        time.sleep(0.05)


def shm_files(domain):
    """Fast DDS files in /dev/shm named after the ports of `domain` (7400 + 250 x domain + offset)."""
    first = 7400 + 250 * domain
    out = set()
    for name in os.listdir("/dev/shm"):
        at = name.find("fastrtps_port")
        digits = name[at + 13:].split("_")[0] if at >= 0 else ""
        if digits.isdigit() and first <= int(digits) < first + 250:
            out.add(name)
    return out


def left_behind(names):
    """Of `names`, those no live process has mapped or open but lone port mutexes: left behind. A port's
    mutex whose segment is gone is Fast DDS's own, not a process that did not close (see is_lone_port_mutex
    in tests/server/support/child_process.hpp)."""
    left = set(names)
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/maps" % pid, encoding="utf-8", errors="replace") as maps:
                for line in maps:
                    at = line.find("/dev/shm/")
                    if at >= 0:
                        left.discard(line[at + 9:].strip())
            for fd in os.listdir("/proc/%s/fd" % pid):
                target = os.readlink("/proc/%s/fd/%s" % (pid, fd))
                if target.startswith("/dev/shm/"):
                    left.discard(target[9:])
        except OSError:
            pass  # the process ended meanwhile, or is not ours to read
    lone = (n for n in left if re.fullmatch(r"sem\.fastrtps_port\d+_mutex", n)
            and not os.path.exists("/dev/shm/" + n[4:-6]))
    return sorted(left - set(lone))


def write_config(full_body, path):
    """full_body.yaml with the feet named (the root walks) and lossless sensor and skeleton streams."""
    with open(full_body, encoding="utf-8") as f:
        yaml = f.read()
    for old, new in (
        ("imu_batch: { reliability: best_effort, history: keep_last, depth: 32 }",
         "imu_batch: { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, "
         "max_blocking_ms: 5000 }"),
        ("skeleton: { reliability: reliable, history: keep_last, depth: 1, durability: transient_local }",
         "skeleton: { reliability: reliable, history: keep_last, depth: 512, durability: transient_local }"),
        ("  floor: false", "  foot_left: foot_l\n  foot_right: foot_r\n  floor: false"),
    ):
        if old not in yaml:
            raise Failure("%s has no '%s' any more" % (full_body, old))
        yaml = yaml.replace(old, new, 1)
    with open(path, "w", encoding="utf-8") as f:
        f.write(yaml)


def write_calibration(mountings_csv, path):
    """The simulator's mountings (sensor_id,segment,qw,qx,qy,qz,...) as mocapd's calibration file."""
    with open(mountings_csv, encoding="utf-8") as f:
        rows = [line.strip().split(",") for line in f.readlines()[1:] if line.strip()]
    with open(path, "w", encoding="utf-8") as f:
        f.write("pose: npose\nheading_deg: 0\nmountings:\n")
        for r in rows:
            f.write('  "%s": [%s, %s, %s, %s]\n' % (r[0], r[2], r[3], r[4], r[5]))


def record(args, work, domain):
    """Runs the walk through mocapd into two takes; returns (the Y-up take's folder, the Z-up one's)."""
    config = os.path.join(work, "walk.yaml")
    write_config(args.config, config)
    common = [args.sim, "--config", config, "--domain", str(domain), "--move", "straight",
              "--seed", "21", "--heading", "35", "--warmup", str(WARMUP_S)]
    # The mountings are the seed's: a moment of the simulator, with no reader, writes them.
    pre = start("sim-mountings", common + ["--duration", "0.01", "--wait-readers", "0", "--truth",
                                           os.path.join(work, "pre.csv")], work)
    if finish(pre, 30) != 0:
        raise Failure("mocap-sim (mountings) failed:\n%s" % output(pre))
    calibration = os.path.join(work, "walk.calibration.yaml")
    write_calibration(os.path.join(work, "pre.mounting.csv"), calibration)

    dds = ["--config", config, "--domain", str(domain)]
    daemon = start("mocapd", [args.mocapd] + dds + ["--calibration-file", calibration], work)
    takes = {}
    recorders = []
    for up in ("y", "z"):
        ready = os.path.join(work, "rec-%s.ready" % up)
        takes[up] = os.path.join(work, "takes-%s" % up)
        recorders.append(start("record-%s" % up, [
            args.record, *dds, "--dir", takes[up], "--take", "walk", "--up", up, "--fps", str(FPS),
            "--ready-file", ready,
            "--idle", str(IDLE_S), "--timeout", str(120 * SLOWDOWN)], work))
        # The ready file: the recorder has matched mocapd's writers, so mocapd is up too.
        wait_until("mocap-record --up %s matched mocapd" % up, lambda r=ready: os.path.exists(r), 20,
                   [daemon, recorders[-1]])
    walk_start = time.monotonic()
    # mocap-sim waits for mocapd's reader, and at the end for its acknowledgements.
    sim = start("sim", common + ["--duration", str(DURATION_S), "--speed", str(SPEED), "--timeout", "20",
                                 "--truth", os.path.join(work, "truth.csv")], work)
    if finish(sim, 60 + DURATION_S) != 0:
        raise Failure("mocap-sim failed:\n%s" % output(sim))
    for r in recorders:
        if finish(r, 30) != 0:
            raise Failure("%s failed:\n%s" % (r.name, output(r)))
        text = output(r)
        if "take walk: actor actor1: " not in text or ", 0 lost -> " not in text:
            raise Failure("%s did not record the take without loss:\n%s" % (r.name, text))
        log("%s: %s" % (r.name, [l for l in text.splitlines() if l.startswith("take walk:")][0]))
    log("walk recorded in %.1f s" % (time.monotonic() - walk_start))
    daemon.send_signal(signal.SIGTERM)
    if finish(daemon, 15) != 0:
        raise Failure("mocapd did not stop cleanly:\n%s" % output(daemon))
    return takes["y"] + "/walk", takes["z"] + "/walk"


def blender_check(args, blender, work, name, bvh, csv, axes=()):
    """Runs blender_check.py on one take (imported with `axes`, default the importer's); returns (exit code,
    its output)."""
    started = time.monotonic()
    argv = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", args.check, "--",
            "--bvh", bvh, "--csv", csv, "--fps", str(FPS), *axes]
    p = start("blender-" + name, argv, work)
    code = finish(p, 120)
    log("blender on %s: exit %d in %.1f s" % (name, code, time.monotonic() - started))
    return code, output(p)


def write_frames(src, dst, change):
    """A copy of the BVH `src` with change(i, values, lines) applied to each frame line's numbers."""
    with open(src, encoding="ascii") as f:
        lines = f.read().splitlines()
    motion = next(i for i, l in enumerate(lines) if l.startswith("Frame Time:")) + 1
    header, frames = lines[:motion], [l.split() for l in lines[motion:] if l.strip()]
    kept = []
    for i, values in enumerate(frames):
        values = change(i, values, header)
        if values is not None:
            kept.append(" ".join(values))
    with open(dst, "w", encoding="ascii") as f:
        f.write("\n".join(header + kept) + "\n")


def channel_of(header, joint, axis=None):
    """The index in a frame line of `joint`'s first rotation channel, or of its rotation about `axis`."""
    index = 0
    current = None
    for line in header:
        words = line.split()
        if words[:1] in (["ROOT"], ["JOINT"]):
            current = words[1]
        elif words[:1] == ["CHANNELS"]:
            channels = words[2:]
            if current == joint:
                rotations = [i for i, c in enumerate(channels) if c.endswith("rotation")]
                at = rotations[0] if axis is None else channels.index(axis + "rotation")
                return index + at
            index += len(channels)
    raise Failure("no joint %s in the BVH" % joint)


def mutations(y_take, z_take, work):
    """Copies of the take broken in one way each, and the check each must fail on."""
    bvh, csv = y_take + "/actor1.bvh", y_take + "/actor1.csv"
    broken = os.path.join(work, "broken")
    os.makedirs(broken, exist_ok=True)
    out = []

    def add(name, message, change=None, source=bvh, text_change=None):
        path = os.path.join(broken, name + ".bvh")
        if change is not None:
            write_frames(source, path, change)
        elif text_change is not None:
            with open(source, encoding="ascii") as f, open(path, "w", encoding="ascii") as out_file:
                out_file.write(text_change(f.read()))
        else:
            shutil.copyfile(source, path)
        out.append((name, path, csv, message))

    with open(bvh, encoding="ascii") as f:
        header = f.read().split("Frame Time:")[0].splitlines()
    frames = int(next(l for l in header if l.startswith("Frames:")).split()[1])
    # The last frame line gone, Frames: as it was: Blender makes one frame less than the file announces.
    add("one_frame_short", "the action's frame range", lambda i, v, h: None if i == frames - 1 else v)
    # Frame Time to 4 digits: the importer's scene then runs at 59.88 fps, not the take's 60.
    add("frame_time_rounded", "the scene runs at",
        text_change=lambda t: "\n".join("Frame Time: %.4f" % (1.0 / FPS) if l.startswith("Frame Time:") else l
                                        for l in t.split("\n")))
    # The root's position held at its first value: the take walks nowhere.
    first = {}

    def still(i, v, h):
        if i == 0:
            first["xyz"] = v[:3]
        return first["xyz"] + v[3:]

    add("root_still", "the root's horizontal path", still)
    # An elbow's flexion turned by 90 degrees in one frame halfway: a jump of a bone's world orientation.
    jump = channel_of(header, "forearm_l")
    add("elbow_jump", "forearm_l: world orientation",
        lambda i, v, h: v[:jump] + ["%.6f" % (float(v[jump]) + 90.0)] + v[jump + 1:] if i == frames // 2
        else v)
    # Both knees held straight: every knee channel 0.
    knees = [channel_of(header, s) + k for s in ("shank_l", "shank_r") for k in range(3)]
    add("knees_straight", "thigh_l -> shank_l: knee flexion",
        lambda i, v, h: [("0.000000" if j in knees else x) for j, x in enumerate(v)])
    # The Z-up take imported with the importer's default up axis Y: the actor lies on the floor.
    add("up_z", "head above the root above the feet", source=z_take + "/actor1.bvh")
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for name in ("--mocapd", "--sim", "--record", "--config", "--check"):
        p.add_argument(name, required=True)
    args = p.parse_args()
    wanted = os.environ.get("MOCAP_BLENDER") or "blender"
    blender = shutil.which(wanted)
    if not blender:
        unavailable("%s not found (apt-get install blender; scripts/install-deps.sh installs it, or set "
                    "MOCAP_BLENDER)" % wanted)
    domain = int(os.environ["MOCAP_TEST_DOMAIN"])  # set by ctest from tests/test_domains.cmake
    work = tempfile.mkdtemp(prefix="mocap-blender-take-")
    started = time.monotonic()
    shm_before = shm_files(domain)
    try:
        y_take, z_take = record(args, work, domain)
        left = left_behind(shm_files(domain) - shm_before)
        if left:
            raise Failure("Fast DDS files of domain %d left in /dev/shm: %s" % (domain, left))
        for name, take, axes in (("the take", y_take, ()),
                                 ("the --up z take", z_take, ("--axis-forward=-X", "--axis-up=Z"))):
            code, text = blender_check(args, blender, work, name, take + "/actor1.bvh", take + "/actor1.csv",
                                       axes)
            print("\n".join(l for l in text.splitlines() if l.startswith("blender_check:")), flush=True)
            if code != 0:
                raise Failure("Blender's import of %s failed its checks (exit %d):\n%s" % (name, code, text))
        for name, bvh, csv, message in mutations(y_take, z_take, work):
            code, text = blender_check(args, blender, work, name, bvh, csv)
            prefix = "blender_check: FAILED: "
            failed = [l[len(prefix):] for l in text.splitlines() if l.startswith(prefix)]
            expected = [l for l in failed if l.startswith(message)]
            if code != 1 or not expected:
                raise Failure("the take broken as '%s' should fail the check '%s' (exit %d, failed: %s):\n%s"
                              % (name, message, code, failed, text))
            log("broken as %s: fails as it must: %s (%d check(s) failed)" % (name, expected[0], len(failed)))
    except Failure as e:
        log("FAIL: %s" % e)
        log("scratch folder kept: %s" % work)
        return 1
    finally:
        for c in children:
            if c.poll() is None:
                c.kill()
                c.wait()
    shutil.rmtree(work)
    log("passed in %.1f s" % (time.monotonic() - started))
    return 0


if __name__ == "__main__":
    sys.exit(main())
