// SPDX-License-Identifier: MIT
// The viewer of a daemon with several actors (issue 15), in a real browser: mocapd with
// config/two_actors.yaml (actor1 a full body of 17 segments, actor2 an upper body of 11), one mocap-sim per
// actor, mocap-web, and Debian's Chromium headless driven by playwright-core. Asserts from the page's state
// (window.mocapViewer) and its document that both skeletons are drawn, apart and each in its colour, that the
// table has a group of rows per actor under its name, that each actor has its calibration badge, that
// Reset heading for the actor chosen in the selector reaches mocapd as Command.actor (only that actor's
// calibration file is written), and that a command for an actor the daemon does not have, or for a name
// that is no name, comes back refused and the page says so, and that "all actors" addresses each one. Saves
// mocap-web-actors.png.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, env, launchChromium, main, Proc, shmFilesOf, unused, until } from './support.mjs';

const mocapd = env('MOCAPD');
const sim = env('MOCAP_SIM');
const web = env('MOCAP_WEB');
const configDir = env('MOCAP_CONFIG_DIR');
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), 'actors'); // logs (and screenshot) of this run only
// Fast DDS allows domains 0..232 only; 70..73 are this test's (32..39 the viewer and HTTP tests', 50..57
// the hostile-status and access tests', 60..69 tests/deploy's).
const domain = Number(process.env.MOCAP_WEB_TEST_DOMAIN ?? 70 + (process.pid % 4));
const segmentsOf = { actor1: 17, actor2: 11 };

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-actors-'));
  // The example configuration and its actors' files, copied so that the actors' files resolve next to it.
  fs.mkdirSync(path.join(tmp, 'actors'));
  for (const file of ['two_actors.yaml', 'actors/actor1.yaml', 'actors/actor2.yaml']) {
    fs.copyFileSync(path.join(configDir, file), path.join(tmp, file));
  }
  // A fresh state directory: mocapd's default calibration files, <state>/mocapd/mocapd.<actor>.calibration.yaml.
  const state = path.join(tmp, 'state');
  const calibrationFile = (actor) => path.join(state, 'mocapd', `mocapd.${actor}.calibration.yaml`);
  const shmBefore = new Set(shmFilesOf(domain));
  const dds = ['--config', path.join(tmp, 'two_actors.yaml'), '--domain', String(domain)];

  const daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: { XDG_STATE_HOME: state } });
  await daemon.waitFor(/running: 28 segments/, 20000);
  const viewer = new Proc('mocap-web', web, [...dds, '--port', '0'], { outDir });
  const url = (await viewer.waitFor(/mocap-web: (http:\/\/127\.0\.0\.1:\d+\/)/, 20000))[1];
  console.log(`viewer at ${url}, DDS domain ${domain}`);
  const sims = Object.keys(segmentsOf).map((actor) =>
    new Proc(`mocap-sim-${actor}`, sim, [...dds, '--actor', actor, '--speed', 'realtime'], { outDir }));

  const context = await launchChromium(path.join(tmp, 'chromium-profile'));
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
  const viewerState = (fn, arg) => page.evaluate(fn, arg);
  await page.goto(url);

  // Both actors' frames, each with its own segments, and both in the status.
  const counted = await until(() => viewerState((expected) => {
    const perActor = Object.create(null);
    for (const s of Object.values(mocapViewer.segments)) perActor[s.actor] = (perActor[s.actor] ?? 0) + 1;
    const actors = mocapViewer.actors.map((a) => a.actor);
    const complete = Object.entries(expected).every(([a, n]) => perActor[a] === n) && actors.length === 2;
    return complete ? { perActor: { ...perActor }, actors } : null;
  }, segmentsOf), 20000, 'frames of both actors, 17 and 11 segments, and a status naming both');
  check(counted.actors.join() === 'actor1,actor2', `the status names both actors (${counted.actors.join(', ')})`);
  check(true, `the page has every segment of each actor (${JSON.stringify(counted.perActor)})`);

  // The 3D view: each actor's bones, where the skeleton frame puts them (both roots at the same offset in
  // two_actors.yaml: drawn side by side), each actor's joints in a colour of its own.
  const drawn = await until(() => viewerState((expected) => {
    const skeletons = mocapViewer.skeletons();
    return skeletons.length === 2 && skeletons.every((s) => s.bones === expected[s.actor]) ? skeletons : null;
  }, segmentsOf), 10000, 'both skeletons in the 3D view with a bone per segment');
  const [one, two] = drawn;
  check(one.actor === 'actor1' && two.actor === 'actor2', `the scene draws ${one.actor} (${one.bones} bones) and ${two.actor} (${two.bones} bones)`);
  const apart = Math.hypot(...one.root.map((v, i) => v - two.root[i]));
  check(apart > 0.5, `they stand apart: roots ${apart.toFixed(2)} m from one another (${two.actor} moved by ${JSON.stringify(two.shift)})`);
  check(one.jointColour !== two.jointColour, `each actor in its colour (${one.jointColour}, ${two.jointColour})`);
  const note = await viewerState(() => document.getElementById('scene-note').textContent);
  check(note.includes('actor2'), `the scene says which actor is drawn beside the others: "${note}"`);

  // The table: a group per actor, headed by its visible name, a row per segment; a badge per actor.
  await until(() => viewerState(() => document.querySelectorAll('#segments tr[data-segment]').length === 28), 5000,
    'the table to have 28 segment rows');
  const table = await viewerState(() => [...document.querySelectorAll('#segments tbody')].map((body) => {
    const heading = body.querySelector('tr.actor-heading');
    return {
      actor: body.dataset.actor,
      heading: heading.textContent,
      headingShown: getComputedStyle(heading).display !== 'none',
      rows: body.querySelectorAll('tr[data-segment]').length,
      rowsOfOthers: [...body.querySelectorAll('tr[data-segment]')].filter((tr) => tr.dataset.actor !== body.dataset.actor).length,
    };
  }));
  check(table.length === 2 && table.every((g) => g.rows === segmentsOf[g.actor] && g.rowsOfOthers === 0),
    `the table groups its rows by actor: ${table.map((g) => `${g.actor} ${g.rows}`).join(', ')}`);
  check(table.every((g) => g.headingShown && g.heading === g.actor), `each group is headed by its actor's name (${table.map((g) => g.heading).join(', ')})`);
  const badges = await viewerState(() => [...document.querySelectorAll('#actors .badge')].map((b) => b.textContent));
  check(badges.length === 2 && badges[0] === 'actor1: none' && badges[1] === 'actor2: none', `a calibration badge per actor (${badges.join('; ')})`);
  const choice = await viewerState(() => {
    const select = document.getElementById('command-actor');
    return { hidden: select.hidden, options: [...select.options].map((o) => `${o.value}=${o.textContent}`) };
  });
  check(!choice.hidden && choice.options.join() === '=all actors,actor1=actor1,actor2=actor2',
    `the buttons' actor selector offers ${choice.options.join(', ')}`);

  // Reset heading of actor2 alone: mocapd gets Command.actor 'actor2' and writes actor2's file only.
  check(!fs.existsSync(calibrationFile('actor1')) && !fs.existsSync(calibrationFile('actor2')), 'no calibration file before');
  await until(() => viewerState(() => mocapViewer.link?.command_readers > 0), 10000, 'mocapd to read mocap/command');
  await page.selectOption('#command-actor', 'actor2');
  await page.click('#reset-heading');
  const reset = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.command === 'reset_heading' && c.result !== null)),
    10000, 'the daemon to answer reset heading');
  check(reset.actor === 'actor2' && reset.result === 'done', `reset heading of ${reset.actor} (command ${reset.id}): ${reset.result}`);
  const logged = await daemon.waitFor(new RegExp(`command ${reset.id} \\(1\\) from writer \\S+: (.*)`), 5000);
  check(logged[1] === 'done', `mocapd logs it: ${logged[0]}`);
  const status = await until(() => viewerState((id) => (mocapViewer.status.last_command_id === id ? mocapViewer.status : null), reset.id),
    5000, 'the status to carry the command');
  check(status.last_command_result === 'done', `ServerStatus.last_command_result of command ${reset.id}: ${status.last_command_result}`);
  check(fs.existsSync(calibrationFile('actor2')), `actor2's calibration file is written (${calibrationFile('actor2')})`);
  check(!fs.existsSync(calibrationFile('actor1')), 'actor1\'s is not');
  await page.screenshot({ path: path.join(outDir, 'mocap-web-actors.png') });
  console.log(`screenshot: ${path.join(outDir, 'mocap-web-actors.png')}`);

  // A command for an actor the daemon does not have (say, one that was in the selector before the daemon
  // restarted without it): mocapd refuses it, the page shows the refusal as an error. Chosen and sent in one
  // task, before a status could redraw the selector.
  const message = () => viewerState(() => {
    const el = document.getElementById('message');
    return { text: el.textContent, error: el.classList.contains('error') };
  });
  const chooseAndReset = (name) => viewerState((actor) => {
    const select = document.getElementById('command-actor');
    const option = document.createElement('option');
    option.value = actor;
    option.textContent = actor;
    select.appendChild(option);
    select.value = actor;
    document.getElementById('reset-heading').click();
  }, name);
  await chooseAndReset('actor3');
  const refused = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.actor === 'actor3' && c.result !== null)),
    10000, 'the daemon to answer the command for actor3');
  check(refused.result === "rejected: no actor 'actor3'", `a command for actor3 comes back ${refused.result}`);
  const shown = await until(async () => { const m = await message(); return m.text.includes("no actor 'actor3'") ? m : null; },
    5000, 'the page to show the refusal');
  check(shown.error, `the page shows it as an error: "${shown.text}"`);
  check(!fs.existsSync(calibrationFile('actor1')), 'actor1\'s calibration file is still not written');

  // A name that is no name (longer than the wire's bound, with markup): mocap-web refuses it, nothing is
  // sent, and the page shows the reason as text.
  const hostile = `<img src=x onerror=alert(1)>${'n'.repeat(64)}`;
  const sentBefore = await viewerState(() => mocapViewer.commands.length);
  await chooseAndReset(hostile);
  const refusal = await until(async () => { const m = await message(); return /longer than 63 bytes/.test(m.text) ? m : null; },
    5000, 'mocap-web to refuse a name that is too long');
  check(refusal.error && refusal.text.startsWith("actor '<img"), `mocap-web refuses it: "${refusal.text}"`);
  const after = await viewerState(() => ({ commands: mocapViewer.commands.length, images: document.images.length }));
  check(after.commands === sentBefore && after.images === 0, 'no command was sent and the markup stayed text');

  // "all actors": the command goes with an empty actor, and mocapd turns each of them.
  await until(() => viewerState(() => document.getElementById('command-actor').options.length === 3), 5000,
    'the next status to redraw the selector without the made-up actors');
  await page.selectOption('#command-actor', '');
  const sentSoFar = await viewerState(() => mocapViewer.commands.length);
  await page.click('#reset-heading');
  const every = await until(() => viewerState((n) => mocapViewer.commands.slice(n).find((c) => c.result !== null), sentSoFar),
    10000, 'the daemon to answer reset heading of every actor');
  check(every.actor === '' && every.result === 'done', `reset heading of all actors (command ${every.id}, actor "${every.actor}"): ${every.result}`);
  check(fs.existsSync(calibrationFile('actor1')), 'now actor1\'s calibration file is written too');

  check(pageErrors.length === 0, `no errors in the page (${pageErrors.join('; ')})`);
  await context.close();
  const codes = { sims: await Promise.all(sims.map((p) => p.stop())), web: await viewer.stop(), mocapd: await daemon.stop() };
  check(codes.sims.every((c) => c === 0) && codes.web === 0 && codes.mocapd === 0,
    `every process exits 0 on SIGTERM (${JSON.stringify(codes)})`);
  const left = unused(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
