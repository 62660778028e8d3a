// SPDX-License-Identifier: MIT
// mocap-web as an HTTP and WebSocket server, without a browser: its command line, the files it serves
// and only those (path traversal in every spelling gets 404), the WebSocket's origin check and hello,
// commands refused with a reason, a port in use, and a clean stop on SIGTERM.
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import crypto from 'node:crypto';
import { check, env, main, Proc, run, shmFilesOf, unused, until } from './support.mjs';

const web = env('MOCAP_WEB');
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'http'); // logs (and screenshot) of this run only
// Fast DDS allows domains 0..232 only; 36..39 are this test's (32..35 the viewer test's).
const domain = Number(process.env.MOCAP_WEB_TEST_DOMAIN ?? 36 + (process.pid % 4));

/** One raw HTTP/1.1 exchange, so that the request target goes out exactly as written. */
function rawRequest(port, text) {
  return new Promise((resolve, reject) => {
    const socket = net.connect(port, '127.0.0.1');
    let data = Buffer.alloc(0);
    socket.on('connect', () => socket.write(text));
    socket.on('data', (chunk) => {
      data = Buffer.concat([data, chunk]);
    });
    socket.on('end', () => resolve(data));
    socket.on('error', reject);
    setTimeout(() => {
      socket.destroy();
      resolve(data);
    }, 3000);
  });
}

async function get(port, target, method = 'GET') {
  const reply = await rawRequest(port, `${method} ${target} HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nConnection: close\r\n\r\n`);
  const split = reply.indexOf('\r\n\r\n');
  const head = reply.subarray(0, split).toString();
  return { status: Number(head.split(' ')[1]), head, body: reply.subarray(split + 4) };
}

/** A WebSocket client in a few lines (Node 20 has none built in): handshake, masked text frames out,
 * unmasked frames in. */
class RawWebSocket {
  static open(port, headers = {}) {
    return new Promise((resolve, reject) => {
      const socket = net.connect(port, '127.0.0.1');
      const key = crypto.randomBytes(16).toString('base64');
      let buffer = Buffer.alloc(0);
      let ws = null;
      socket.on('connect', () => {
        const extra = Object.entries(headers).map(([k, v]) => `${k}: ${v}\r\n`).join('');
        socket.write(`GET /ws HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
          `Sec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\n${extra}\r\n`);
      });
      socket.on('data', (chunk) => {
        buffer = Buffer.concat([buffer, chunk]);
        if (!ws) {
          const split = buffer.indexOf('\r\n\r\n');
          if (split < 0) return;
          const head = buffer.subarray(0, split).toString();
          buffer = buffer.subarray(split + 4);
          ws = new RawWebSocket(socket, Number(head.split(' ')[1]), head);
          resolve(ws);
        }
        ws.feed(buffer);
        buffer = Buffer.alloc(0);
      });
      socket.on('error', reject);
    });
  }

  constructor(socket, status, head) {
    Object.assign(this, { socket, status, head, pending: Buffer.alloc(0), messages: [] });
  }

  feed(chunk) {
    this.pending = Buffer.concat([this.pending, chunk]);
    for (;;) {
      if (this.pending.length < 2) return;
      let length = this.pending[1] & 0x7f;
      let offset = 2;
      if (length === 126) {
        if (this.pending.length < 4) return;
        length = this.pending.readUInt16BE(2);
        offset = 4;
      } else if (length === 127) {
        if (this.pending.length < 10) return;
        length = Number(this.pending.readBigUInt64BE(2));
        offset = 10;
      }
      if (this.pending.length < offset + length) return;
      const opcode = this.pending[0] & 0x0f;
      if (opcode === 1) this.messages.push(JSON.parse(this.pending.subarray(offset, offset + length).toString()));
      this.pending = this.pending.subarray(offset + length);
    }
  }

  send(text) {
    const payload = Buffer.from(text);
    const mask = crypto.randomBytes(4);
    const header = payload.length < 126 ? Buffer.from([0x81, 0x80 | payload.length])
      : Buffer.from([0x81, 0x80 | 126, payload.length >> 8, payload.length & 0xff]);
    const masked = Buffer.from(payload.map((b, i) => b ^ mask[i % 4]));
    this.socket.write(Buffer.concat([header, mask, masked]));
  }

  async next(type, timeoutMs = 5000, accept = () => true) {
    return until(() => {
      const i = this.messages.findIndex((m) => m.type === type && accept(m));
      return i >= 0 ? this.messages.splice(i, 1)[0] : null;
    }, timeoutMs, `a "${type}" message`);
  }

  close() {
    this.socket.destroy();
  }
}

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const shmBefore = new Set(shmFilesOf(domain));

  // The command line.
  const help = await run(web, ['--help']);
  check(help.code === 0 && /--port/.test(help.output) && /--bind/.test(help.output) && /--max-rate/.test(help.output),
    '--help exits 0 and lists --port, --bind and --max-rate');
  for (const bad of [['--port', '70000'], ['--bind', 'localhost:80'], ['--max-rate', '0'], ['--no-such-option'],
    ['--root', '/no/such/dir']]) {
    const r = await run(web, bad);
    check(r.code === 1, `mocap-web ${bad.join(' ')} exits 1 (got ${r.code}): ${r.output.trim().split('\n')[0]}`);
  }

  const a = new Proc('web-a', web, ['--config', config, '--domain', String(domain), '--port', '0'], { outDir });
  const url = (await a.waitFor(/mocap-web: (http:\/\/127\.0\.0\.1:(\d+)\/)/, 15000));
  const port = Number(url[2]);
  check(port > 0, `mocap-web --port 0 picked port ${port} and printed ${url[1]}`);

  // The files it serves.
  const index = await get(port, '/');
  check(index.status === 200 && /text\/html/.test(index.head) && index.body.toString().includes('mocap-web'),
    'GET / is the page (200, text/html)');
  for (const [target, type] of [['/app.js', 'text/javascript'], ['/vendor/three/three.module.js', 'text/javascript'],
    ['/vendor/three/addons/controls/OrbitControls.js', 'text/javascript'], ['/style.css', 'text/css'],
    ['/index.html?x=1', 'text/html']]) {
    const r = await get(port, target);
    check(r.status === 200 && r.head.toLowerCase().includes(`content-type: ${type}`), `GET ${target}: 200, ${type}`);
  }
  const head = await get(port, '/', 'HEAD');
  check(head.status === 200 && head.body.length === 0 && /content-length: [1-9]/i.test(head.head),
    'HEAD / has a length and no body');
  check((await get(port, '/', 'POST')).status === 405, 'POST / is 405');
  check((await get(port, '/no-such-file.js')).status === 404, 'an unknown file is 404');

  // Nothing outside the page: the page directory's neighbours (../npm/package.json is in the build tree),
  // the source tree and /etc/passwd, in plain, encoded, doubled and backslash spellings.
  const pageDir = path.dirname(env('MOCAP_WEB_PAGE_INDEX'));
  check(fs.existsSync(path.join(pageDir, '..', 'npm', 'package.json')), 'a file beside the page exists to aim at');
  for (const target of ['/../npm/package.json', '/vendor/../../npm/package.json', '/%2e%2e/npm/package.json',
    '/..%2fnpm%2fpackage.json', '/../../../../../../etc/passwd', '/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd',
    '//etc/passwd', '/..\\..\\..\\etc\\passwd', '/vendor/three/../../../CMakeCache.txt', '/./index.html/..',
    'http://127.0.0.1/../npm/package.json', '/vendor', '/vendor/']) {
    const r = await get(port, target);
    const body = r.body.toString();
    check(r.status >= 400 && !body.includes('root:') && !body.includes('"lockfileVersion"') && !body.includes('mocap-web-page'),
      `GET ${target} is refused (${r.status})`);
  }

  // The WebSocket: only from the page's own origin; a hello first; commands checked.
  const foreign = await RawWebSocket.open(port, { Origin: 'http://evil.example' });
  check(foreign.status === 403, `a WebSocket from another origin is refused (${foreign.status})`);
  foreign.close();
  const ws = await RawWebSocket.open(port, { Origin: `http://127.0.0.1:${port}` });
  check(ws.status === 101, 'a WebSocket from the page\'s origin is accepted (101)');
  const hello = await ws.next('hello');
  check(hello.program === 'mocap-web' && hello.domain === domain, `the first message is hello (domain ${hello.domain})`);
  const link = await ws.next('link', 3000, (m) => m.browsers === 1);
  check(link.status_writers === 0, 'a link message every second says: no mocapd, one browser');
  ws.send('{"type":"command","command":"calibrate"}');
  const noDaemon = await ws.next('command_error');
  check(/no mocapd/.test(noDaemon.message), `calibrate without a daemon is refused: ${noDaemon.message}`);
  ws.send('{"type":"command","command":"format_disk"}');
  check(/unknown command/.test((await ws.next('command_error')).message), 'an unknown command is refused');
  ws.send('{"type":"command","command":"calibrate","argument":"../x"}');
  check(/pose name/.test((await ws.next('command_error')).message), 'a bad pose argument is refused');
  ws.send('not json');
  check(/JSON/.test((await ws.next('command_error')).message), 'text that is not JSON is refused');
  ws.close();

  // A port in use.
  const b = await run(web, ['--config', config, '--domain', String(domain), '--port', String(port)]);
  check(b.code === 3 && /in use/i.test(b.output), `a second mocap-web on port ${port} exits 3: ${b.output.trim()}`);

  check((await a.stop()) === 0, 'SIGTERM stops mocap-web with exit 0');
  const left = unused(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
});
