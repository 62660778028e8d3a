// SPDX-License-Identifier: MIT
// The viewer in a real browser: mocapd + mocap-sim (17 IMUs, real time) + mocap-web, and Debian's Chromium
// headless driven by playwright-core. Asserts from the page's state (window.mocapViewer) that frames
// arrive at no more than --max-rate and bones move, that pressing calibrate takes the daemon to
// done, that a sensor whose stream stops shows as stale (and no other), that reset heading
// reaches the daemon, and that the page reconnects by itself when mocap-web and when mocapd restart.
// Saves a screenshot (mocap-web.png) in the output directory.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, env, launchChromium, main, Proc, shmFilesOf, sleep, unused, until } from './support.mjs';

const mocapd = env('MOCAPD');
const sim = env('MOCAP_SIM');
const web = env('MOCAP_WEB');
const config = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'viewer'); // logs (and screenshot) of this run only
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const maxRate = 20;
const stoppedSensor = 'imu-07'; // hand_l in config/full_body.yaml
const stopAfterS = 14;
// mocap-sim's actor stands still in the N-pose for the first 5 s of its script, then walks; a warm-up of
// the same pose before it leaves a loaded machine more time to press Calibrate while the actor is still.
const warmupS = 2;
const walkStartS = warmupS + 5; // simulated time; stamps are that + 1 s

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-test-'));
  // A fresh state directory: mocapd must not load a calibration saved by an earlier run.
  const daemonEnv = { XDG_STATE_HOME: path.join(tmp, 'state') };
  const shmBefore = new Set(shmFilesOf(domain));
  const dds = ['--config', config, '--domain', String(domain)];

  let daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: daemonEnv });
  let viewer = new Proc('mocap-web', web, [...dds, '--port', '0', '--max-rate', String(maxRate)], { outDir });
  const url = (await viewer.waitFor(/mocap-web: (http:\/\/127\.0\.0\.1:(\d+)\/)/, 20000))[1];
  const port = url.match(/:(\d+)\//)[1];
  console.log(`viewer at ${url}, DDS domain ${domain}`);

  const context = await launchChromium(path.join(tmp, 'chromium-profile'));
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => {
    // While mocap-web is down (on purpose, below) each reconnection attempt logs a refused connection.
    if (m.type() === 'error' && !/ERR_CONNECTION_REFUSED/.test(m.text())) pageErrors.push(m.text());
  });
  const viewerState = (fn, arg) => page.evaluate(fn, arg);
  await page.goto(url);

  await until(() => viewerState(() => mocapViewer.connected && mocapViewer.status !== null), 15000,
    'the page to connect and show the daemon status');
  const initial = await viewerState(() => ({ calibration: mocapViewer.calibration, webgl: mocapViewer.webgl }));
  check(initial.calibration === 'none', `before calibrating the page shows ${initial.calibration}`);
  check(initial.webgl, 'the page has a WebGL 3D view');
  // Calibrate needs mocapd's command reader to have matched mocap-web's writer.
  await until(() => viewerState(() => mocapViewer.link?.command_readers > 0), 10000, 'mocapd to read mocap/command');

  // The actor: the still calibration pose, then walking; one hand's sensor dies at stopAfterS.
  const actor = new Proc('mocap-sim', sim, [...dds, '--speed', 'realtime', '--warmup', String(warmupS),
    '--stop-sensor', stoppedSensor, '--stop-after', String(stopAfterS)], { outDir });
  const simStart = Date.now();
  await until(() => viewerState(() => mocapViewer.frames > 0 && Object.keys(mocapViewer.segments).length === 17), 10000,
    'frames with 17 segments');

  // Calibrate while the actor stands still, then watch the daemon go through the states to DONE.
  await page.click('#calibrate');
  const sent = await until(() => viewerState(() => mocapViewer.commands[0]), 5000, 'the page to send calibrate');
  // By the actor's own clock (a slow start of mocap-sim, e.g. under ASan, takes none of its standing time).
  const pressedAt = (await viewerState(() => mocapViewer.lastFrame.stamp_ns)) * 1e-9 - 1;
  check(sent.command === 'calibrate' && pressedAt < walkStartS - 1.5,
    `calibrate sent as command ${sent.id} at ${pressedAt.toFixed(1)} s of mocap-sim's script, while the actor stands still`);
  const seen = new Set();
  await until(async () => {
    const c = await viewerState(() => mocapViewer.calibration);
    seen.add(c);
    return c === 'done' || c === 'failed';
  }, 30000, 'the daemon to report calibration done');
  const afterCalibration = await viewerState(() => ({
    calibration: mocapViewer.calibration, status: mocapViewer.status, command: mocapViewer.commands[0] }));
  check(afterCalibration.calibration === 'done',
    `the daemon's status says calibration done after ${((Date.now() - simStart) / 1000).toFixed(1)} s (states seen: ${[...seen].join(', ')}; ${afterCalibration.status.calibration_message})`);
  check(afterCalibration.status.last_command_id === sent.id, `the daemon's last command is ours (${sent.id}): ${afterCalibration.status.last_command_result}`);
  const calibratedSegments = await viewerState(() => Object.values(mocapViewer.segments).filter((s) => s.calibrated).length);
  check(calibratedSegments === 17, `every segment is calibrated in the frames (${calibratedSegments} of 17)`);

  // Frames arrive, at no more than --max-rate, and bones move between two moments of the walk.
  await until(() => viewerState((t) => mocapViewer.lastFrame?.stamp_ns * 1e-9 > t, 1 + walkStartS + 1.2), 15000,
    'the actor to be walking');
  // Snapshots every 250 ms for 3 s; the gait repeats, so compare every one with the first.
  const take = () => viewerState(() => ({ frames: mocapViewer.frames, t: performance.now(), bones: mocapViewer.snapshot() }));
  const a = await take();
  let b = a;
  let moved = 0;
  let movedName = '';
  let extent = 0;
  while (b.t - a.t < 3000) {
    await sleep(250);
    b = await take();
    for (const [name, bone] of Object.entries(b.bones)) {
      const d = Math.hypot(...bone.end.map((v, i) => v - a.bones[name].end[i]));
      if (d > moved) [moved, movedName] = [d, name];
      extent = Math.max(extent, ...bone.end.map(Math.abs), ...bone.position.map(Math.abs));
    }
  }
  const rate = ((b.frames - a.frames) * 1000) / (b.t - a.t);
  // The upper bound is the limit; the lower one only says frames keep coming on a loaded machine.
  check(rate > maxRate * 0.25 && rate <= maxRate * 1.1, `frames arrive at ${rate.toFixed(1)}/s over 3 s (--max-rate ${maxRate})`);
  check(extent > 0.3, `the bones have positions (largest coordinate ${extent.toFixed(2)} m)`);
  check(moved > 0.1, `bones move while walking (most: ${movedName}'s end, ${(moved * 100).toFixed(1)} cm from where it was at the first of 12 snapshots in 3 s)`);

  // The stopped sensor shows as stale, in the page's state and on its table row; no other sensor does.
  await until(() => viewerState((id) => mocapViewer.sensors[id]?.stale, stoppedSensor), (stopAfterS + 10) * 1000 - (Date.now() - simStart),
    `${stoppedSensor} to show as stale`);
  const staleAt = (Date.now() - simStart) / 1000;
  // Only that one (a stall of the whole loaded machine could make every sensor stale for a moment).
  const stale = await until(() => viewerState((id) => {
    const sensors = mocapViewer.staleSensors();
    const row = document.querySelector(`tr[data-segment="${mocapViewer.sensors[id].segment}"]`)?.className;
    return sensors.length === 1 && row === 'stale' ? { sensors, row } : null;
  }, stoppedSensor), 5000, `${stoppedSensor} alone to be stale, in the state and on its table row`);
  check(stale.sensors.length === 1 && stale.sensors[0] === stoppedSensor,
    `only ${stoppedSensor} is stale (${stale.sensors.join(', ')}), shown ${(staleAt - stopAfterS).toFixed(1)} s after its stream stopped`);
  check(stale.row === 'stale', `its table row is marked stale (class "${stale.row}")`);
  await page.screenshot({ path: path.join(outDir, 'mocap-web.png') });
  console.log(`screenshot: ${path.join(outDir, 'mocap-web.png')}`);

  // Reset heading reaches the daemon too.
  await page.click('#reset-heading');
  const reset = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.command === 'reset_heading' && c.result !== null)),
    5000, 'the daemon to answer reset heading');
  check(reset.result === 'done', `reset heading (command ${reset.id}): ${reset.result}`);

  // mocap-web restarts on the same port: the page reconnects by itself and frames flow again.
  check((await viewer.stop()) === 0, 'mocap-web stops with exit 0 on SIGTERM');
  await until(() => viewerState(() => !mocapViewer.connected), 5000, 'the page to notice mocap-web went away');
  const framesBefore = await viewerState(() => mocapViewer.frames);
  viewer = new Proc('mocap-web', web, [...dds, '--port', port, '--max-rate', String(maxRate)], { outDir });
  await viewer.waitFor(/mocap-web: http/, 20000);
  await until(() => viewerState((n) => mocapViewer.connected && mocapViewer.connects === 2 && mocapViewer.frames > n + 5, framesBefore),
    15000, 'the page to reconnect to the restarted mocap-web and get frames');
  check(true, 'the page reconnected to the restarted mocap-web and frames flow again');

  // mocapd restarts: the page shows it gone, then frames come back without touching the page.
  check((await daemon.stop()) === 0, 'mocapd stops with exit 0 on SIGTERM');
  await until(() => viewerState(() => document.getElementById('daemon').dataset.state === 'offline'), 8000,
    'the page to show mocapd offline');
  const framesWithoutDaemon = await viewerState(() => mocapViewer.frames);
  daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: daemonEnv });
  await until(() => viewerState((n) => mocapViewer.frames > n + 5 && document.getElementById('daemon').dataset.state === 'online',
    framesWithoutDaemon), 20000, 'frames from the restarted mocapd');
  check(true, 'frames from the restarted mocapd reach the page, with no reload');

  check(pageErrors.length === 0, `no errors in the page (${pageErrors.join('; ')})`);
  await context.close();
  const codes = { sim: await actor.stop(), web: await viewer.stop(), mocapd: await daemon.stop() };
  check(codes.sim === 0 && codes.web === 0 && codes.mocapd === 0, `every process exits 0 on SIGTERM (${JSON.stringify(codes)})`);
  const left = unused(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
