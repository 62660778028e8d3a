// SPDX-License-Identifier: MIT
// mocap-web against a slowloris (docs/web.md, "Who may connect"): 100 connections from one client, each
// sending an unfinished request head a byte a second and reopened when dropped, and 16 more from each of
// four other addresses, 164 in all against 64 HTTP slots. A normal visitor (from 127.0.0.1, the attackers
// from 127.0.0.2 to .6) must get the page within 2 s throughout: one client holds at most 16 connections,
// a request head must arrive within 5 s, and a new connection takes the place of the one that has waited
// longest for its head. Bounded: 20 s of attack.
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { check, env, leftBehind, main, Proc, shmFilesOf, sleep } from './support.mjs';
import { get } from './raw_client.mjs';

const web = env('MOCAP_WEB');
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'slowloris');
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const attackMs = 20000;

/** A connection from `localAddress` that trickles a request head and opens again whenever it is dropped. */
class Trickler {
  constructor(port, localAddress, stats) {
    Object.assign(this, { port, localAddress, stats, stopped: false });
    this.open();
  }

  open() {
    if (this.stopped) return;
    const socket = net.connect({ port: this.port, host: '127.0.0.1', localAddress: this.localAddress });
    this.socket = socket;
    socket.on('connect', () => {
      this.stats.opened += 1;
      socket.write(`GET / HTTP/1.1\r\nHost: 127.0.0.1:${this.port}\r\nX-Slow: `);
      this.timer = setInterval(() => socket.destroyed || socket.write('a'), 1000);
    });
    socket.on('error', () => {});
    socket.on('close', () => {
      clearInterval(this.timer);
      this.stats.dropped += 1;
      setTimeout(() => this.open(), 50);
    });
  }

  stop() {
    this.stopped = true;
    clearInterval(this.timer);
    this.socket.destroy();
  }
}

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const shmBefore = new Set(shmFilesOf(domain));
  const server = new Proc('mocap-web', web, ['--config', config, '--domain', String(domain), '--port', '0'], { outDir });
  const port = Number((await server.waitFor(/mocap-web: http:\/\/127\.0\.0\.1:(\d+)\//, 20000))[1]);

  const stats = { opened: 0, dropped: 0 };
  const attackers = [];
  for (let i = 0; i < 100; i += 1) attackers.push(new Trickler(port, '127.0.0.2', stats));
  for (const address of ['127.0.0.3', '127.0.0.4', '127.0.0.5', '127.0.0.6']) {
    for (let i = 0; i < 16; i += 1) attackers.push(new Trickler(port, address, stats));
  }
  // The attack in place: one address refused beyond its 16, and all 64 slots taken (a new one evicted one).
  await server.waitFor(/HTTP connections from there[\s\S]*to make room for a new one|to make room for a new one[\s\S]*HTTP connections from there/, 10000);

  const loads = [];
  const start = Date.now();
  while (Date.now() - start < attackMs) {
    const t0 = Date.now();
    let status = 0;
    try {
      status = (await get(port, '/')).status;
    } catch {
      status = -1;
    }
    loads.push({ status, ms: Date.now() - t0 });
    await sleep(Math.max(0, 1000 - (Date.now() - t0)));
  }
  for (const a of attackers) a.stop();

  const served = loads.filter((l) => l.status === 200 && l.ms <= 2000);
  const slowest = Math.max(...loads.map((l) => l.ms));
  console.log(`slowloris: ${served.length} of ${loads.length} page loads within 2 s (slowest ${slowest} ms); ` +
    `the attackers opened ${stats.opened} connections, ${stats.dropped} were dropped`);
  check(loads.length >= 15, `the visitor tried ${loads.length} page loads in ${attackMs / 1000} s`);
  check(served.length === loads.length, `every page load got the page within 2 s (${served.length} of ${loads.length})`);
  check(stats.dropped > 0, 'mocap-web dropped attacking connections');
  check(/HTTP connections from there/.test(server.output), 'mocap-web refused connections beyond 16 from one address');
  check(/to make room for a new one/.test(server.output), 'mocap-web closed a connection that sent no head for a new one');
  check((await server.stop()) === 0, 'mocap-web exits 0 on SIGTERM');
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
});
