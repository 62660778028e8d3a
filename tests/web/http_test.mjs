// SPDX-License-Identifier: MIT
// mocap-web as an HTTP and WebSocket server, without a browser: its command line, the files it serves and
// only those (path traversal in every spelling gets 404) with headers that keep other sites out, the Host and
// Origin checks, the WebSocket's hello, commands refused with a reason, and what a hostile client sends
// (docs/web.md, "What a browser may send"): fields of the wrong type, binary, non-UTF-8 and oversized frames,
// a flood of 10 000 messages, an oversized or endless request header. Each gets an error reply or a clean
// close, the other browsers are served throughout, and mocap-web ends with exit 0 on SIGTERM. A port in use
// exits 3. (access_test.mjs: --allow-host, the token, the connection caps.)
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { check, env, leftBehind, main, Proc, run, shmFilesOf, sleep, until } from './support.mjs';
import { frame, get, parseReply, rawRequest, RawWebSocket } from './raw_client.mjs';

const web = env('MOCAP_WEB');
/** A masked frame (text by default). */
const frameOf = (payload, opcode = 1, fin = true) => frame(payload, { opcode, fin });
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'http'); // logs (and screenshot) of this run only
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const shmBefore = new Set(shmFilesOf(domain));

  // The command line.
  const help = await run(web, ['--help']);
  check(help.code === 0 && /--port/.test(help.output) && /--bind/.test(help.output) && /--max-rate/.test(help.output),
    '--help exits 0 and lists --port, --bind and --max-rate');
  for (const bad of [['--port', '70000'], ['--bind', 'localhost:80'], ['--max-rate', '0'], ['--no-such-option'],
    ['--root', '/no/such/dir'], ['--max-clients', '0'], ['--allow-host', 'a b'], ['--allow-host', 'x:0'],
    ['--allow-host', 'evil.example/'], ['--bind', '0.0.0.0'], ['--bind', '::']]) {
    const r = await run(web, bad);
    check(r.code === 1, `mocap-web ${bad.join(' ')} exits 1 (got ${r.code}): ${r.output.trim().split('\n')[0]}`);
  }
  const open = await run(web, ['--bind', '0.0.0.0']);
  check(/not a loopback address.*--token FILE/.test(open.output), 'a --bind that is not loopback asks for --token FILE');
  // Token files: missing, readable by others, too short; each exits 2 naming the file (before any DDS).
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-http-'));
  const tokenFile = (name, content, mode) => {
    const file = path.join(tmp, name);
    fs.writeFileSync(file, content, { mode });
    fs.chmodSync(file, mode);
    return file;
  };
  for (const [file, why] of [[path.join(tmp, 'none'), /cannot read/], [tokenFile('public', 'a'.repeat(40), 0o644), /others/],
    [tokenFile('short', 'abc\n', 0o600), /32 to 256/]]) {
    const r = await run(web, ['--config', config, '--domain', String(domain), '--token', file]);
    check(r.code === 2 && r.output.includes(file) && why.test(r.output), `--token ${path.basename(file)} exits 2: ${r.output.trim()}`);
  }

  const a = new Proc('web-a', web, ['--config', config, '--domain', String(domain), '--port', '0'], { outDir });
  // A client that never finishes its request (one header byte a second): mocap-web must drop it.
  const slow = net.connect(Number((await a.waitFor(/127\.0\.0\.1:(\d+)\//, 15000))[1]), '127.0.0.1');
  let slowClosedAt = 0;
  const slowStart = Date.now();
  slow.on('close', () => (slowClosedAt = Date.now()));
  slow.on('error', () => {});
  slow.write('GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ');
  const trickle = setInterval(() => slow.destroyed || slow.write('a'), 1000);
  const url = (await a.waitFor(/mocap-web: (http:\/\/127\.0\.0\.1:(\d+)\/)/, 15000));
  const port = Number(url[2]);
  check(port > 0, `mocap-web --port 0 picked port ${port} and printed ${url[1]}`);

  // The files it serves.
  const index = await get(port, '/');
  check(index.status === 200 && /text\/html/.test(index.head) && index.body.toString().includes('mocap-web'),
    'GET / is the page (200, text/html)');
  const csp = index.headers['content-security-policy'] ?? '';
  check(/script-src 'self'/.test(csp) && /frame-ancestors 'none'/.test(csp) && /connect-src 'self'/.test(csp) &&
    index.headers['x-frame-options'] === 'DENY' && index.headers['referrer-policy'] === 'no-referrer' &&
    index.headers['x-content-type-options'] === 'nosniff',
  `the page allows only its own scripts and connections, no framing, no Referer (${csp})`);
  check(!/<script(?![^>]*\bsrc=)[^>]*>/.test(index.body.toString()), 'the page has no inline script (the policy would block it)');
  for (const [target, type] of [['/app.js', 'text/javascript'], ['/vendor/three/three.module.js', 'text/javascript'],
    ['/vendor/three/addons/controls/OrbitControls.js', 'text/javascript'], ['/style.css', 'text/css'],
    ['/index.html?x=1', 'text/html']]) {
    const r = await get(port, target);
    check(r.status === 200 && r.head.toLowerCase().includes(`content-type: ${type}`), `GET ${target}: 200, ${type}`);
  }
  const head = await get(port, '/', { method: 'HEAD' });
  check(head.status === 200 && head.body.length === 0 && /content-length: [1-9]/i.test(head.head),
    'HEAD / has a length and no body');
  check((await get(port, '/', { method: 'POST' })).status === 405, 'POST / is 405');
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

  // Host: the bound address or localhost, with our port; anything else (what a DNS-rebinding page sends) 421.
  check((await get(port, '/', { host: `localhost:${port}` })).status === 200, 'Host localhost:PORT is served');
  check((await get(port, '/', { host: `LOCALHOST:${port}` })).status === 200, 'host names are case-insensitive');
  for (const host of ['attacker.example', `attacker.example:${port}`, `127.0.0.1.nip.io:${port}`, `localhost:${port + 1}`,
    '127.0.0.1', `localhost.:${port}`, '', null]) {
    const r = await get(port, '/', { host });
    check(r.status === 421 && !r.body.toString().includes('<html'), `Host ${JSON.stringify(host)} is refused (${r.status}): ${r.body.toString().trim()}`);
  }
  const http10 = parseReply(await rawRequest(port, 'GET / HTTP/1.0\r\n\r\n'));
  check(http10.status === 421, `HTTP/1.0 without Host is refused (${http10.status})`);
  for (const [name, second] of [['Host', `Host: attacker.example:${port}`], ['Origin', `Origin: http://127.0.0.1:${port}\r\nOrigin: http://evil.example`]]) {
    const twice = parseReply(await rawRequest(port, `GET / HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\n${second}\r\n\r\n`));
    check(twice.status === 400 && !twice.body.toString().includes('<html'), `two ${name} headers are refused (${twice.status})`);
  }
  const rebound = await RawWebSocket.open(port, { host: `attacker.example:${port}` });
  check(rebound.status === 421, `a WebSocket with a foreign Host and its matching Origin is refused (${rebound.status})`);
  rebound.close();

  // Origin: the page's own only; none at all (not a browser) only with --allow-no-origin (access_test.mjs).
  for (const origin of ['http://evil.example', `http://localhost:${port}`, 'null', `http://127.0.0.1:${port}.evil.example`, null]) {
    const ws = await RawWebSocket.open(port, { origin });
    check(ws.status === 403, `a WebSocket with Origin ${JSON.stringify(origin)} is refused (${ws.status}): ${ws.body.toString().trim()}`);
    ws.close();
  }
  const ws = await RawWebSocket.open(port, { protocols: ['mocap-web'] });
  check(ws.status === 101 && ws.headers['sec-websocket-protocol'] === 'mocap-web',
    'a WebSocket from the page\'s origin is accepted (101, subprotocol mocap-web)');
  const hello = await ws.next('hello');
  check(hello.program === 'mocap-web' && hello.domain === domain && hello.max_clients === 8,
    `the first message is hello (domain ${hello.domain}, at most ${hello.max_clients} browsers)`);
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

  // Each of these gets a reason, and the connection stays: thrown out of the I/O thread, any of them would
  // abort mocap-web.
  for (const text of ['{"type":1}', '{"type":null}', '{"type":"command","command":5}', '{"type":"command","command":null}',
    '{"type":"command","command":"calibrate","argument":{}}', '{"type":["command"]}', '[]', '"x"', '1e999', '{"type":"\u0000"}',
    '{"type":"command","command":"\uD800"}', `${'['.repeat(2000)}${']'.repeat(2000)}`]) {
    ws.send(text);
    const reply = await ws.next('command_error');
    check(typeof reply.message === 'string' && reply.message.length > 0, `${text.slice(0, 40)} → command_error: ${reply.message}`);
  }
  ws.send(Buffer.from([0x01, 0x02, 0xff]), 2);
  check(/binary/.test((await ws.next('command_error')).message), 'a binary message is refused with a reason');
  ws.send('{"type":"command","command":"calibrate"}');
  check(/no mocapd/.test((await ws.next('command_error')).message), 'and the same connection still serves');
  ws.close();

  // A second browser watches throughout: it keeps getting its link messages while the others misbehave.
  const watcher = await RawWebSocket.open(port);
  await watcher.next('hello');
  const links = () => watcher.messages.filter((m) => m.type === 'link');

  // Text that is not UTF-8: Beast closes with 1007 (invalid payload). A message above 4 KiB: 1009 (too big),
  // also when it comes in many small fragments.
  for (const [what, bytes, code] of [
    ['invalid UTF-8', [Buffer.from([0x81, 0x80 | 4, 0, 0, 0, 0, 0xff, 0xfe, 0xfd, 0x22])], 1007],
    ['a 100 kB frame', [frameOf(Buffer.alloc(100000, 0x41))], 1009],
    ['a frame claiming 2^62 bytes', [Buffer.from([0x81, 0xff, 0x40, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4])], 1009],
  ]) {
    const bad = await RawWebSocket.open(port);
    await bad.next('hello');
    for (const b of bytes) bad.raw(b);
    const closed = await bad.closedBy();
    check(closed === code, `${what}: mocap-web closes that WebSocket with ${closed} (${bad.closeReason ?? ''})`);
  }
  {
    const bad = await RawWebSocket.open(port);
    await bad.next('hello');
    const piece = Buffer.alloc(1000, 0x41);
    bad.raw(Buffer.concat([...Array(6).keys()].map((i) => frameOf(piece, i === 0 ? 1 : 0, false))));
    const closed = await bad.closedBy();
    check(closed === 1009, `6 fragments of 1000 bytes: closed with ${closed}`);
  }

  // A flood: 10 000 messages at once. The burst of 20 is answered (and one more per 1/10 s the flood takes to
  // read); one reply says the rest are dropped. mocap-web keeps serving the flooder and the watcher.
  const flooder = await RawWebSocket.open(port);
  await flooder.next('hello');
  const started = Date.now();
  flooder.raw(Buffer.concat(Array.from({ length: 10000 }, () => frameOf(Buffer.from('{"type":"command","command":"calibrate"}')))));
  const answered = () => flooder.messages.filter((m) => m.type === 'command_error' && /no mocapd/.test(m.message)).length;
  const counted = await until(() => {
    const l = links().at(-1);
    return l && l.rate_limited + answered() === 10000 ? l : null;
  }, 15000, 'mocap-web to count every message of the flood');
  const took = (Date.now() - started) / 1000;
  const limited = await flooder.next('command_error', 1000, (m) => /too many messages/.test(m.message));
  check(answered() >= 20 && answered() <= 20 + 10 * took + 1,
    `of 10 000 messages at once ${answered()} are answered, ${counted.rate_limited} dropped and counted within ${took.toFixed(1)} s: ${limited.message}`);
  check(flooder.closeCode === null && !flooder.ended, 'the flooder\'s connection stays open');
  const linksDuring = links().length;
  await sleep(2100); // the rate refills: 10 a second
  const before = answered();
  flooder.send('{"type":"command","command":"calibrate"}');
  const again = await until(() => answered() > before, 3000, 'the flooder to be answered again');
  check(again, 'after 2 s the flooder is answered again');
  check(links().length > linksDuring, 'the watcher got its link messages throughout');
  flooder.close();

  // A request header above 8 KiB: 431.
  const big = parseReply(await rawRequest(port, `GET / HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nX-Big: ${'a'.repeat(9000)}\r\n\r\n`));
  check(big.status === 431, `a request header above 8 KiB is refused (${big.status})`);
  const garbage = parseReply(await rawRequest(port, '\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03 not http\r\n\r\n'));
  check(garbage.status === 400, `bytes that are not HTTP (a TLS hello) get 400 (${garbage.status})`);

  // A port in use.
  const b = await run(web, ['--config', config, '--domain', String(domain), '--port', String(port)]);
  check(b.code === 3 && /in use/i.test(b.output), `a second mocap-web on port ${port} exits 3: ${b.output.trim()}`);

  // The client that never finished its request head was dropped after mocap-web's head deadline (5 s).
  await until(() => slowClosedAt > 0, 25000 - (Date.now() - slowStart), 'mocap-web to drop the endless request');
  clearInterval(trickle);
  check(slowClosedAt - slowStart >= 4500, `a request that never ends is dropped after ${((slowClosedAt - slowStart) / 1000).toFixed(1)} s`);
  const lastLink = watcher.messages.filter((m) => m.type === 'link').at(-1);
  check(lastLink.handler_errors === 0, `no handler failed (${lastLink.handler_errors}); ${lastLink.refused} requests refused`);
  watcher.close();
  check(a.alive, 'mocap-web is still running');
  check((await a.stop()) === 0, 'SIGTERM stops mocap-web with exit 0');
  check(/refused Host/.test(a.output) && /refused Origin/.test(a.output) && !/terminate|exception/i.test(a.output),
    'its log names what it refused, and no exception');
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
