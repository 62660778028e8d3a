// SPDX-License-Identifier: MIT
// mocap-web against a ServerStatus whose every name holds bytes that are not UTF-8 and control characters
// (encoding them, nlohmann's json throws type_error.316, which would abort mocap-web with rc 134; and because
// the status is transient_local, every restarted mocap-web would meet it again). A real stray publisher
// (hostile_status.cpp) writes it over DDS; mocap-web must pass it to the browser escaped, refuse to command a
// daemon of that name with a reason, keep the connection, and survive a restart while the publisher is still
// there.
import fs from 'node:fs';
import path from 'node:path';
import { check, env, leftBehind, main, Proc, shmFilesOf } from './support.mjs';
import { RawWebSocket } from './raw_client.mjs';

const web = env('MOCAP_WEB');
const hostile = env('MOCAP_WEB_HOSTILE_STATUS');
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'hostile_status');
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const dds = ['--config', config, '--domain', String(domain)];

// What hostile_status.cpp appends to every name, as names.hpp's escaped() shows it.
const tail = '\\xff\\xfe\\x80\\xe2\\x82\\x1b[31m\\x01';

/** Every string in a parsed message, at any depth. */
const stringsOf = (value) => (typeof value === 'string' ? [value]
  : value && typeof value === 'object' ? Object.values(value).flatMap(stringsOf) : []);

/** Opens a WebSocket to the mocap-web `proc` and returns it with the first status it got. */
async function statusFrom(proc) {
  const port = Number((await proc.waitFor(/mocap-web: http:\/\/127\.0\.0\.1:(\d+)\//, 20000))[1]);
  const ws = await RawWebSocket.open(port);
  check(ws.status === 101, `${proc.name}: the WebSocket opens (${ws.status})`);
  return { ws, status: await ws.next('status', 15000) };
}

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const shmBefore = new Set(shmFilesOf(domain));

  const stray = new Proc('hostile-status', hostile, dds, { outDir });
  await stray.waitFor(/published/, 20000);
  const first = new Proc('web-1', web, [...dds, '--port', '0'], { outDir });
  const { ws, status } = await statusFrom(first);
  const expected = {
    server: `srv${tail}`, last_unknown_sensor: `unknown${tail}`, take: `take${tail}`,
    last_command_result: `rejected: ${tail}`,
  };
  for (const [key, value] of Object.entries(expected)) {
    check(status[key] === value, `status.${key} reaches the browser escaped: ${JSON.stringify(status[key])}`);
  }
  check(status.actors[0].actor === `actor${tail}` && status.actors[0].calibration_message === `pose ${tail}` &&
    status.sensors[0].sensor_id === `imu${tail}` && status.sensors[0].segment === `segment${tail}` &&
    status.sensors[0].last_error === `error ${tail}`, 'so do the actor\'s and the sensor\'s names');
  const raw = stringsOf(status).filter((s) => /[\u0000-\u001f\u007f-\u009f\ufffd]/.test(s));
  check(raw.length === 0, `no control character or replacement character in any string (${JSON.stringify(raw)})`);

  // A command to a daemon whose name is not a valid one: refused with a reason, nothing sent.
  ws.send('{"type":"command","command":"reset_heading"}');
  const refused = await ws.next('command_error');
  check(/not a valid name/.test(refused.message) && refused.message.includes(`srv${tail}`),
    `a command to it is refused: ${refused.message}`);
  // A hostile browser's messages (http_test.mjs) on the same connection: each refused with a reason, the
  // connection kept.
  for (const text of ['{"type":1}', '{"type":null}', '{"type":"command","command":5}']) {
    ws.send(text);
    const reply = await ws.next('command_error');
    check(reply.message.length > 0, `${text} → command_error: ${reply.message}`);
  }
  const link = await ws.next('link', 3000, (m) => m.browsers === 1);
  check(link.handler_errors === 0 && !ws.ended, `the connection stays, no handler failed (${link.handler_errors})`);
  ws.close();
  check((await first.stop()) === 0, 'web-1 is alive and exits 0 on SIGTERM');

  // Restarted while the stray publisher still holds its transient_local status: it gets it, and lives.
  const second = new Proc('web-2', web, [...dds, '--port', '0'], { outDir });
  const again = await statusFrom(second);
  check(again.status.server === `srv${tail}`, 'a restarted mocap-web gets the same status and shows it escaped');
  again.ws.close();
  check((await second.stop()) === 0, 'web-2 is alive and exits 0 on SIGTERM');
  check((await stray.stop()) === 0, 'the stray publisher exits 0');
  for (const proc of [first, second]) {
    check(!/terminate|exception|type_error/i.test(proc.output), `${proc.name}'s log has no exception`);
  }
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
});
