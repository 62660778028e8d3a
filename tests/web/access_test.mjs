// SPDX-License-Identifier: MIT
// Who may use mocap-web (docs/web.md, "Who may connect"), each refusal against a real mocap-web and, beside
// it, the legitimate use that must still work: the access token (--token: no WebSocket without it, with it
// the page's commands reach a real mocapd and it acts on them), the connection cap (--max-clients: one more
// gets 503, a slot that frees is taken again), the Host allow-list (--allow-host: named hosts are served, a
// DNS-rebinding page's Host is not, and the Origin must be the allowed Host's own) and --allow-no-origin. The
// page in Debian's Chromium: opened with #token=TOKEN it connects, takes the token out of the address bar and
// its Reset heading reaches mocapd; opened without, it is refused and says how to open it.
// (http_test.mjs: the default Host and Origin rules, the token files refused at start.)
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, env, launchChromium, leftBehind, main, Proc, shmFilesOf, until } from './support.mjs';
import { get, RawWebSocket } from './raw_client.mjs';

const web = env('MOCAP_WEB');
const mocapd = env('MOCAPD');
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'access');
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const dds = ['--config', config, '--domain', String(domain)];

const portOf = async (proc) => Number((await proc.waitFor(/mocap-web: http:\/\/127\.0\.0\.1:(\d+)\//, 20000))[1]);

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const shmBefore = new Set(shmFilesOf(domain));
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-access-'));
  const token = 'a1B2.c3_D4~e5-'.repeat(4); // 56 characters of every kind allowed
  const tokenFile = path.join(tmp, 'token');
  fs.writeFileSync(tokenFile, `${token}\n`, { mode: 0o600 });

  // ---- the token, and the connection cap -------------------------------------------------------------
  // A fresh state directory: mocapd must not load a calibration saved by an earlier run.
  const daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: { XDG_STATE_HOME: path.join(tmp, 'state') } });
  const a = new Proc('web-token', web, [...dds, '--port', '0', '--token', tokenFile, '--max-clients', '2'], { outDir });
  const port = await portOf(a);
  check((await get(port, '/')).status === 200, 'the page itself is served without the token (it carries none)');
  for (const [protocols, why] of [[null, /#token=TOKEN/], [['mocap-web'], /#token=TOKEN/],
    [['mocap-web', `mocap-token.${token.slice(0, -1)}x`], /wrong access token/],
    [['mocap-web', `mocap-token.${token.slice(0, -1)}`], /wrong access token/],
    [['mocap-web', `mocap-token.${token}x`], /wrong access token/],
    [['mocap-web', `mocap-token.${token}`, 'mocap-token.other'], /more than one/]]) {
    const ws = await RawWebSocket.open(port, { protocols });
    check(ws.status === 403 && why.test(ws.body.toString()),
      `a WebSocket offering ${JSON.stringify(protocols)?.slice(0, 60)} is refused (${ws.status}): ${ws.body.toString().trim()}`);
    ws.close();
  }
  const offer = ['mocap-web', `mocap-token.${token}`];
  const operator = await RawWebSocket.open(port, { protocols: offer });
  check(operator.status === 101 && operator.headers['sec-websocket-protocol'] === 'mocap-web',
    'with the token the WebSocket opens (101), and mocap-web selects its subprotocol, never the token');
  await operator.next('hello');
  await operator.next('link', 15000, (m) => m.command_readers > 0 && m.status_writers > 0);
  // A matched status writer is not yet a status: mocap-web learns the daemon to address from the first one.
  await operator.next('status', 15000);
  operator.send('{"type":"command","command":"reset_heading"}');
  const sent = await until(() => operator.messages.find((m) => m.type === 'command_sent' || m.type === 'command_error'),
    5000, 'mocap-web\'s reply to the command');
  check(sent.type === 'command_sent' && sent.command === 'reset_heading' && sent.server.length > 0, `its command is sent: ${JSON.stringify(sent)}`);
  const acted = await operator.next('status', 15000, (m) => m.last_command_id === sent.id);
  check(typeof acted.last_command_result === 'string' && acted.last_command_result.length > 0,
    `and mocapd acted on command ${sent.id}: ${acted.last_command_result}`);

  // The cap: a second browser fits, a third gets 503 with Retry-After; refused WebSockets took no slot.
  const second = await RawWebSocket.open(port, { protocols: offer });
  check(second.status === 101, 'a second browser is accepted (--max-clients 2)');
  await second.next('hello');
  const third = await RawWebSocket.open(port, { protocols: offer });
  check(third.status === 503 && third.headers['retry-after'] === '5' && /--max-clients 2/.test(third.body.toString()),
    `a third is refused (${third.status}, Retry-After ${third.headers['retry-after']}): ${third.body.toString().trim()}`);
  third.close();
  const full = await second.next('link', 3000, (m) => m.browsers === 2);
  check(full.refused >= 7, `mocap-web counts the refusals (${full.refused}) and 2 browsers`);
  second.close();
  const later = await until(async () => {
    const ws = await RawWebSocket.open(port, { protocols: offer });
    if (ws.status === 101) return ws;
    ws.close();
    return null;
  }, 5000, 'the closed browser\'s slot to free');
  await later.next('hello');
  check(true, 'once a browser leaves, a new one takes its slot');
  later.close();
  operator.close();

  // The page in a browser, with and without the token.
  const context = await launchChromium(path.join(tmp, 'chromium-profile'), { viewport: { width: 1000, height: 600 } });
  const pageErrors = [];
  const withToken = context.pages()[0] ?? (await context.newPage());
  withToken.on('pageerror', (e) => pageErrors.push(String(e)));
  await withToken.goto(`http://127.0.0.1:${port}/#token=${token}`);
  await until(() => withToken.evaluate(() => mocapViewer.connected && mocapViewer.status !== null), 15000,
    'the page opened with #token= to connect');
  const kept = await withToken.evaluate(() => ({ hash: location.hash, offered: mocapViewer.tokenOffered }));
  check(kept.offered && kept.hash === '', `the page with the token connects, and the token left the address bar ("${kept.hash}")`);
  await withToken.click('#reset-heading');
  const reset = await until(() => withToken.evaluate(() => mocapViewer.commands.find((c) => c.result !== null)), 10000,
    'mocapd\'s result for the page\'s Reset heading');
  check(reset.command === 'reset_heading' && reset.result === 'done', `its Reset heading reaches mocapd: ${reset.result}`);
  const without = await context.newPage(); // a new tab: no token in its sessionStorage
  without.on('pageerror', (e) => pageErrors.push(String(e)));
  await without.goto(`http://127.0.0.1:${port}/`);
  const told = await until(() => without.evaluate(() => (mocapViewer.connects === 0 &&
    /#token=TOKEN/.test(document.getElementById('message').textContent) ? document.getElementById('message').textContent : null)),
  10000, 'the page without the token to say why it cannot connect');
  check(true, `the page without the token is refused and says: ${told}`);
  check(pageErrors.length === 0, `no errors in the pages (${pageErrors.join('; ')})`);
  await context.close();
  check((await a.stop()) === 0, 'web-token exits 0 on SIGTERM');

  // ---- --allow-host and --allow-no-origin ------------------------------------------------------------
  const b = new Proc('web-hosts', web, [...dds, '--port', '0', '--allow-host', 'Viewer.Studio.example',
    '--allow-host', 'tunnel.example:8443', '--allow-no-origin'], { outDir });
  const p = await portOf(b);
  for (const host of [`viewer.studio.example:${p}`, 'tunnel.example:8443', `127.0.0.1:${p}`, `localhost:${p}`]) {
    check((await get(p, '/', { host })).status === 200, `Host ${host} is served`);
  }
  for (const host of ['viewer.studio.example', `tunnel.example:${p}`, 'tunnel.example', `evil.example:${p}`,
    `viewer.studio.example.evil.example:${p}`]) {
    const r = await get(p, '/', { host });
    check(r.status === 421, `Host ${host} is refused (${r.status})`);
  }
  const tunnel = await RawWebSocket.open(p, { host: 'tunnel.example:8443', origin: 'https://tunnel.example:8443' });
  check(tunnel.status === 101, 'a WebSocket through the tunnel, from the page\'s own https origin, is accepted');
  await tunnel.next('hello');
  tunnel.close();
  for (const origin of [`http://viewer.studio.example:${p}`, 'https://evil.example', `http://tunnel.example:8443.evil.example`]) {
    const ws = await RawWebSocket.open(p, { host: 'tunnel.example:8443', origin });
    check(ws.status === 403, `with Host tunnel.example:8443, Origin ${origin} is refused (${ws.status}): ${ws.body.toString().trim()}`);
    ws.close();
  }
  const script = await RawWebSocket.open(p, { origin: null });
  check(script.status === 101, 'with --allow-no-origin a WebSocket without Origin (a script) is accepted');
  await script.next('hello');
  script.close();
  const foreign = await RawWebSocket.open(p, { host: `evil.example:${p}`, origin: null });
  check(foreign.status === 421, `but not with a foreign Host (${foreign.status})`);
  foreign.close();
  check((await b.stop()) === 0, 'web-hosts exits 0 on SIGTERM');

  check((await daemon.stop()) === 0, 'mocapd exits 0 on SIGTERM');
  for (const proc of [a, b]) check(!/terminate|exception/i.test(proc.output), `${proc.name}'s log has no exception`);
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
