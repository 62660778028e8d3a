// SPDX-License-Identifier: MIT
// What the mocap-web tests share: child processes with their output kept (and written to the test's
// output directory), polling, checks that name what failed, Fast DDS /dev/shm leftovers of a domain, and
// Debian's Chromium headless.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

export function env(name) {
  const v = process.env[name];
  if (!v) throw new Error(`environment variable ${name} is not set (the test is meant to run under ctest)`);
  return v;
}

/** How many times slower the programs run in this build (4 under the sanitizers, tests/CMakeLists.txt). */
export const slowdown = Number(process.env.MOCAP_SANITIZER_SLOWDOWN ?? '1');

export class TestFailure extends Error {}

export function check(condition, message) {
  if (!condition) throw new TestFailure(message);
  console.log(`ok: ${message}`);
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Polls `probe` (sync or async) every 100 ms until it returns a truthy value; throws naming `what`. */
export async function until(probe, timeoutMs, what) {
  const deadline = Date.now() + timeoutMs;
  for (;;) {
    const value = await probe();
    if (value) return value;
    if (Date.now() > deadline) throw new TestFailure(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await sleep(100);
  }
}

const running = new Set();

/** A child process; its stdout and stderr are kept and copied to `<outDir>/<name>.log`. */
export class Proc {
  constructor(name, exe, args, { outDir, extraEnv = {} } = {}) {
    this.name = name;
    this.output = '';
    this.log = fs.createWriteStream(path.join(outDir, `${name}.log`), { flags: 'a' });
    this.log.write(`$ ${exe} ${args.join(' ')}\n`);
    this.child = spawn(exe, args, { env: { ...process.env, ...extraEnv }, stdio: ['ignore', 'pipe', 'pipe'] });
    const keep = (chunk) => {
      this.output += chunk.toString();
      this.log.write(chunk);
    };
    this.child.stdout.on('data', keep);
    this.child.stderr.on('data', keep);
    this.exited = new Promise((resolve) => {
      this.child.on('exit', (code, signal) => {
        running.delete(this);
        this.code = code;
        this.log.write(`[exit ${code ?? signal}]\n`);
        resolve(code ?? 128);
      });
    });
    running.add(this);
  }

  get alive() {
    return this.code === undefined;
  }

  /** The first match of `regex` in the output so far or to come. */
  async waitFor(regex, timeoutMs) {
    return until(() => {
      const m = this.output.match(regex);
      if (m) return m;
      if (!this.alive) throw new TestFailure(`${this.name} exited (${this.code}) before printing ${regex}:\n${this.output}`);
      return null;
    }, timeoutMs, `${this.name} to print ${regex}`);
  }

  /** SIGTERM, then SIGKILL after `graceMs` (5 s, times the slowdown); resolves to the exit code (128 + n
   * for a signal). Under ASan a daemon's exit (its entities, the leak check) outlasted 5 s on a loaded machine. */
  async stop(graceMs = 5000 * slowdown) {
    if (!this.alive) return this.code;
    this.child.kill('SIGTERM');
    const timer = setTimeout(() => this.child.kill('SIGKILL'), graceMs);
    const code = await this.exited;
    clearTimeout(timer);
    return code;
  }
}

/** Kills whatever is still running (after a failure), SIGTERM first. */
export async function stopAll() {
  await Promise.all([...running].map((p) => p.stop(3000)));
}

/** Runs a program to its end; resolves to { code, output }. */
export function run(exe, args, timeoutMs = 10000) {
  return new Promise((resolve) => {
    const child = spawn(exe, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let output = '';
    child.stdout.on('data', (c) => (output += c));
    child.stderr.on('data', (c) => (output += c));
    const timer = setTimeout(() => child.kill('SIGKILL'), timeoutMs);
    child.on('exit', (code, signal) => {
      clearTimeout(timer);
      resolve({ code: code ?? 128, signal, output });
    });
  });
}

/** Fast DDS files in /dev/shm named after the ports of `domain` (7400 + 250 × domain + offset). */
export function shmFilesOf(domain) {
  const first = 7400 + 250 * domain;
  return fs.readdirSync('/dev/shm').filter((name) => {
    const m = name.match(/fastrtps_port(\d+)/);
    return m && Number(m[1]) >= first && Number(m[1]) < first + 250;
  });
}

/**
 * Of `names`, those no live process has mapped or open but lone port mutexes: left behind. A port's
 * mutex whose segment is gone is Fast DDS's own, not a process that did not close (see
 * is_lone_port_mutex in tests/server/support/child_process.hpp).
 */
export function leftBehind(names) {
  const left = new Set(names);
  for (const pid of fs.readdirSync('/proc').filter((p) => /^\d+$/.test(p))) {
    try {
      for (const line of fs.readFileSync(`/proc/${pid}/maps`, 'utf8').split('\n')) {
        const i = line.indexOf('/dev/shm/');
        if (i >= 0) left.delete(line.slice(i + 9));
      }
      for (const fd of fs.readdirSync(`/proc/${pid}/fd`)) {
        const target = fs.readlinkSync(`/proc/${pid}/fd/${fd}`);
        if (target.startsWith('/dev/shm/')) left.delete(target.slice(9));
      }
    } catch {
      // the process ended meanwhile, or is not ours to read
    }
  }
  return [...left].filter((name) => {
    const lone = name.match(/^sem\.(fastrtps_port\d+)_mutex$/);
    return !(lone && !fs.existsSync(`/dev/shm/${lone[1]}`));
  });
}

/** Runs `body`; on any failure stops the children, prints their output and exits 1. */
export async function main(body) {
  try {
    await body();
    console.log('PASS');
    process.exit(0);
  } catch (e) {
    console.error(`FAIL: ${e instanceof TestFailure ? e.message : e.stack}`);
    await stopAll();
    process.exit(1);
  }
}

/**
 * Debian's Chromium ($CHROMIUM), headless, driven by playwright-core from the build tree's npm ci
 * ($MOCAP_WEB_NODE_MODULES), with a fresh profile in `profileDir`; WebGL without a GPU (SwiftShader). It
 * never downloads a browser. Resolves to the browser context (close() it).
 */
export function launchChromium(profileDir, { viewport = { width: 1400, height: 800 } } = {}) {
  const require = createRequire(path.join(env('MOCAP_WEB_NODE_MODULES'), 'node_modules.js'));
  const { chromium } = require('playwright-core');
  return chromium.launchPersistentContext(profileDir, {
    executablePath: env('CHROMIUM'),
    headless: true,
    viewport,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', '--disable-quic', '--enable-unsafe-swiftshader'],
  });
}
