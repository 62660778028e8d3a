// SPDX-License-Identifier: MIT
// The viewer in a real browser: mocapd + mocap-sim (17 IMUs, real time, walking 20 m across the room) +
// mocap-web, and Debian's Chromium headless driven by playwright-core. Asserts from the page's state
// (window.mocapViewer) that frames arrive at no more than --max-rate and bones move, that pressing calibrate
// takes the daemon to done, that a sensor whose stream stops shows as stale (and no other), that the path
// walked grows under the actor and the camera and the floor grid follow it (also after the user turned the
// view), that reset heading reaches the daemon, that reset position puts the actor back and starts its path
// again, and that the page reconnects by itself when mocap-web and when mocapd restart.
// Saves a screenshot (mocap-web.png) in the output directory.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, env, launchChromium, leftBehind, main, Proc, shmFilesOf, sleep, until } from './support.mjs';

const mocapd = env('MOCAPD');
const sim = env('MOCAP_SIM');
const web = env('MOCAP_WEB');
const fullBody = env('MOCAP_CONFIG');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'viewer'); // logs (and screenshot) of this run only
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const maxRate = 20;
const stoppedSensor = 'imu-07'; // hand_l in config/full_body.yaml
const stopAfterS = 14;
// mocap-sim --move straight: the actor stands still in the N-pose for the warm-up and 2 s more, then walks
// 20 m along +x in 24.5 s, then stands; the warm-up leaves a loaded machine time to press Calibrate while
// the actor is still.
const warmupS = 5;
const walkStartS = warmupS + 2; // simulated time; stamps are that + 1 s
const PATH_SPACING_M = 0.02; // scene.js: the path's points are at least this far apart

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-test-'));
  // A fresh state directory: mocapd must not load a calibration saved by an earlier run.
  const daemonEnv = { XDG_STATE_HOME: path.join(tmp, 'state') };
  const shmBefore = new Set(shmFilesOf(domain));
  // config/full_body.yaml with the feet named: mocapd moves the actor through the room (docs/root_motion.md).
  // And mocap/imu lossless: under the sanitizers on a loaded machine, best-effort samples were lost, a gap
  // restarted the filters and put the walking root back over the origin, which the checks of the path
  // below would take for the page's fault.
  const config = path.join(tmp, 'walking.yaml');
  const yaml = fs.readFileSync(fullBody, 'utf8');
  check(yaml.includes('\n  floor: false'), `${fullBody} still has "  floor: false" to put the feet before`);
  check(/^  imu: .*$/m.test(yaml), `${fullBody} still has an "  imu:" topic line`);
  fs.writeFileSync(config, yaml
    .replace('\n  floor: false', '\n  foot_left: foot_l\n  foot_right: foot_r\n  floor: false')
    .replace(/^  imu: .*$/m, '  imu: { reliability: reliable, history: keep_all, depth: 200, heartbeat_ms: 2, max_blocking_ms: 5000 }'));
  const dds = ['--config', config, '--domain', String(domain)];

  let daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: daemonEnv });
  await daemon.waitFor(/skeleton\.root_motion = from the feet foot_l, foot_r/, 20000);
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

  // The actor: the still calibration pose, then walking away; one hand's sensor dies at stopAfterS.
  const actor = new Proc('mocap-sim', sim, [...dds, '--speed', 'realtime', '--move', 'straight', '--warmup', String(warmupS),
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

  // The actor walks away: under it the page draws the path its root walked, and the camera and the floor grid
  // go along. Each look is one moment of the page (the latest frame and what it drew from it).
  const look = () => viewerState(() => {
    const f = mocapViewer.lastFrame;
    return { root: f.root, path: mocapViewer.path(f.actor), view: mocapViewer.view(),
      header: document.querySelector(`#root-info [data-actor="${CSS.escape(f.actor)}"]`)?.textContent };
  });
  const floor = (v) => v.slice(0, 2);
  const apart = (p, q) => Math.hypot(p[0] - q[0], p[1] - q[1]);
  const minus = (p, q) => p.map((v, i) => v - q[i]);
  /**
   * A look once the root is more than `metres` along the floor from where it was in `from`, at a moment it
   * hangs from a standing foot: a walk has moments with neither foot's stance confirmed yet (the root then
   * rides the feet's tracks), so one look alone could fall on one.
   */
  const walkedOn = (from, metres) => until(async () => {
    const l = await look();
    return apart(l.root.position, from.root.position) > metres && l.root.source === 'pinned' ? l : null;
  }, 10000, `the actor to walk ${metres} m further, its root pinned on a foot`);
  const w0 = await look();
  const w1 = await walkedOn(w0, 1.5);
  const walked = apart(w1.root.position, w0.root.position);
  check(/^root pinned · L [●○] R [●○]$/.test(w1.header) && /●/.test(w1.header),
    `the walking actor's root is pinned on its feet, and the header says so: "${w1.header}"`);
  const steps = w1.path.slice(1).map((p, i) => apart(p, w1.path[i]));
  const kept = w0.path.slice(0, -1).every((p, i) => p[0] === w1.path[i][0] && p[1] === w1.path[i][1]);
  check(w1.path.length > w0.path.length + walked / 0.2 && kept,
    `the path grew from ${w0.path.length} to ${w1.path.length} points while the root walked ${walked.toFixed(2)} m, ` +
    'the points it had kept as they were');
  const shortest = Math.min(...steps.slice(0, -1));
  check(shortest >= PATH_SPACING_M - 1e-6 && Math.max(...steps) < 1,
    `its points are ${(shortest * 100).toFixed(1)} cm apart at least (spacing ${PATH_SPACING_M * 100} cm), ` +
    `${(Math.max(...steps) * 100).toFixed(1)} cm at most`);
  const end = apart(w1.path.at(-1), w1.root.position);
  check(end < 0.001, `the path ends where the latest frame's root is, on the floor (${(end * 1000).toFixed(2)} mm off; ` +
    `root at [${w1.root.position.map((v) => v.toFixed(2)).join(', ')}])`);
  // The orbit's target keeps its place relative to the root, and the camera its place relative to the target.
  const trailing = (w) => minus(floor(w.view.target), floor(w.root.position));
  const eye = (w) => minus(w.view.camera, w.view.target);
  const lag = apart(trailing(w1), trailing(w0));
  const eyeMoved = Math.hypot(...minus(eye(w1), eye(w0)));
  const rose = Math.abs(w1.view.target[2] - w0.view.target[2]);
  check(lag < 0.03 && eyeMoved < 0.01 && rose < 0.001,
    `the camera follows: its target moved ${apart(w1.view.target, w0.view.target).toFixed(2)} m along the floor with the root's ` +
    `${walked.toFixed(2)} m (${(lag * 100).toFixed(1)} cm apart from it; up ${(rose * 1000).toFixed(1)} mm), ` +
    `the camera ${(eyeMoved * 100).toFixed(1)} cm off its place from the target`);
  const grid = w1.view.grid;
  const offCentre = apart(grid.centre, w1.root.position);
  check(grid.centre[2] === 0 && offCentre <= grid.cell * Math.SQRT1_2 && grid.size >= 20,
    `the floor grid (${grid.size} m, ${grid.cell} m cells) lies at z = 0 and goes along: its centre ` +
    `[${floor(grid.centre).join(', ')}] ${offCentre.toFixed(2)} m from the root`);
  await page.screenshot({ path: path.join(outDir, 'mocap-web.png') });
  console.log(`screenshot: ${path.join(outDir, 'mocap-web.png')}`);

  // The user turns the view (a drag on the 3D view): the camera keeps the new angle and still follows.
  const canvas = await page.locator('#scene canvas').boundingBox();
  const [cx, cy] = [canvas.x + canvas.width / 2, canvas.y + canvas.height / 2];
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(cx + 150, cy, { steps: 10 });
  await page.mouse.up();
  const afterDrag = await look();
  const w2 = await walkedOn(afterDrag, 0.5);
  // The orbit's damping may still be turning the view (slowly, at the few frames a second of a loaded
  // machine's software WebGL); a turn changes neither the target nor the camera's distance from it.
  const azimuth = (w) => Math.atan2(eye(w)[1], eye(w)[0]) * 180 / Math.PI;
  const turn = Math.abs(((azimuth(w2) - azimuth(w1) + 540) % 360) - 180);
  const lagAfterTurn = apart(trailing(w2), trailing(afterDrag));
  const distance = (w) => Math.hypot(...eye(w));
  const nearer = Math.abs(distance(w2) - distance(w1));
  check(turn > 10 && lagAfterTurn < 0.03 && nearer < 0.01,
    `the user turned the view by ${turn.toFixed(0)}° (a drag of 150 px); over the ${apart(w2.root.position, afterDrag.root.position).toFixed(2)} m ` +
    `walked next the target followed (${(lagAfterTurn * 100).toFixed(1)} cm) and the camera kept its distance from it ` +
    `(${distance(w2).toFixed(2)} m, ${(nearer * 100).toFixed(1)} cm off)`);

  // Reset heading reaches the daemon too.
  await page.click('#reset-heading');
  const reset = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.command === 'reset_heading' && c.result !== null)),
    5000, 'the daemon to answer reset heading');
  check(reset.result === 'done', `reset heading (command ${reset.id}): ${reset.result}`);

  // Reset position puts the actor back over the origin: its path starts again there and the camera comes along.
  const farthest = (w) => Math.max(...w.path.map((p) => Math.hypot(...p)));
  const beforeReset = await look();
  await page.click('#reset-position');
  const resetPosition = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.command === 'reset_position' && c.result !== null)),
    5000, 'the daemon to answer reset position');
  check(resetPosition.result === 'done', `reset position (command ${resetPosition.id}): ${resetPosition.result}`);
  const afterReset = await until(async () => {
    const l = await look();
    return Math.hypot(...floor(l.root.position)) < 1 ? l : null;
  }, 5000, 'the root to be back over the origin');
  check(farthest(beforeReset) > 5 && farthest(afterReset) < 1.5,
    `the path started again: before the reset it reached ${farthest(beforeReset).toFixed(2)} m from the origin, ` +
    `after it ${farthest(afterReset).toFixed(2)} m (${afterReset.path.length} points; the root ${Math.hypot(...floor(afterReset.root.position)).toFixed(2)} m)`);
  const lagAfterReset = apart(trailing(afterReset), trailing(beforeReset));
  check(lagAfterReset < 0.03 && apart(afterReset.view.target, beforeReset.view.target) > 5,
    `the camera came back with the root: its target moved ${apart(afterReset.view.target, beforeReset.view.target).toFixed(2)} m, ` +
    `${(lagAfterReset * 100).toFixed(1)} cm from where it was relative to the root`);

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
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
