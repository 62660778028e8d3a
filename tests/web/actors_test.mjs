// SPDX-License-Identifier: MIT
// The viewer of a daemon with several actors (docs/web.md), in a real browser: mocapd with
// config/two_actors.yaml (actor1 a full body of 17 segments, actor2 an upper body of 11), one mocap-sim per
// actor, mocap-web, and Debian's Chromium headless driven by playwright-core. Asserts from the page's state
// (window.mocapViewer) and its document that both skeletons are drawn, apart and each in its colour, that the
// table has a group of rows per actor under its name, that each actor has its calibration badge, that
// Reset heading for the actor chosen in the selector reaches mocapd as Command.actor (only that actor's
// calibration file is written), and that a command for an actor the daemon does not have, or for a name
// that is no name, comes back refused and the page says so, and that "all actors" addresses each one. Saves
// mocap-web-actors.png. With the argument `hostile-names` the two actors are renamed in the copied
// configuration to names a page could trip over but mocapd accepts ("__proto__" and HTML markup), and
// everything above must hold for them too: they reach the page as text and key nothing with a prototype.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { check, env, launchChromium, leftBehind, main, Proc, shmFilesOf, TestFailure, until } from './support.mjs';

const mocapd = env('MOCAPD');
const sim = env('MOCAP_SIM');
const web = env('MOCAP_WEB');
const configDir = env('MOCAP_CONFIG_DIR');
const hostileNames = process.argv[2] === 'hostile-names';
// The logs (and screenshot) of this run only.
const outDir = path.join(env('MOCAP_WEB_TEST_OUT'), hostileNames ? 'actors-hostile-names' : 'actors');
const domain = Number(env('MOCAP_TEST_DOMAIN')); // this test's own (tests/test_domains.cmake)
const partition = `mocap-web-actors-${process.pid}`; // keeps two build trees that run it at once apart
// [name, segments] of each actor, in the configuration's order (arrays: "__proto__" is no key here either).
const actors = [[hostileNames ? '__proto__' : 'actor1', 17], [hostileNames ? '<img src=x onerror=alert(1)>"\'&amp;' : 'actor2', 11]];
const [first, second] = actors.map(([name]) => name);
const noActor = 'actor3';

await main(async () => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mocap-web-actors-'));
  // The example configuration and its actors' files, copied so that the actors' files resolve next to it.
  fs.mkdirSync(path.join(tmp, 'actors'));
  fs.copyFileSync(path.join(configDir, 'two_actors.yaml'), path.join(tmp, 'two_actors.yaml'));
  actors.forEach(([name], i) => {
    const file = `actors/actor${i + 1}.yaml`;
    const yaml = fs.readFileSync(path.join(configDir, file), 'utf8');
    check(yaml.includes(`  name: actor${i + 1}\n`), `${file} names its actor actor${i + 1}`);
    // JSON's string is YAML's double-quoted scalar.
    fs.writeFileSync(path.join(tmp, file), yaml.replace(`  name: actor${i + 1}\n`, `  name: ${JSON.stringify(name)}\n`));
  });
  // A fresh state directory: mocapd's default calibration files, <state>/mocapd/mocapd.<actor>.calibration.yaml.
  const state = path.join(tmp, 'state');
  const calibrationFile = (actor) => path.join(state, 'mocapd', `mocapd.${actor}.calibration.yaml`);
  const shmBefore = new Set(shmFilesOf(domain));
  const dds = ['--config', path.join(tmp, 'two_actors.yaml'), '--domain', String(domain), '--partition', partition];

  const daemon = new Proc('mocapd', mocapd, dds, { outDir, extraEnv: { XDG_STATE_HOME: state } });
  await daemon.waitFor(/running: 28 segments/, 20000);
  const viewer = new Proc('mocap-web', web, [...dds, '--port', '0'], { outDir });
  const url = (await viewer.waitFor(/mocap-web: (http:\/\/127\.0\.0\.1:\d+\/)/, 20000))[1];
  console.log(`viewer at ${url}, DDS domain ${domain}, partition ${partition}`);
  const sims = actors.map(([name], i) =>
    new Proc(`mocap-sim-${i + 1}`, sim, [...dds, '--actor', name, '--speed', 'realtime'], { outDir }));

  const context = await launchChromium(path.join(tmp, 'chromium-profile'));
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
  page.on('dialog', (d) => {
    pageErrors.push(`a dialog opened: ${d.message()}`);
    d.dismiss();
  });
  const viewerState = (fn, arg) => page.evaluate(fn, arg);
  await page.goto(url);

  // Both actors' frames, each with its own segments, and both in the status.
  const counted = await until(() => viewerState((expected) => {
    const segments = Object.values(mocapViewer.segments);
    const perActor = expected.map(([name]) => [name, segments.filter((s) => s.actor === name).length]);
    const named = mocapViewer.actors.map((a) => a.actor);
    const complete = expected.every(([, n], i) => perActor[i][1] === n) && named.length === 2;
    return complete ? { perActor, named } : null;
  }, actors), 20000, 'frames of both actors, 17 and 11 segments, and a status naming both');
  check(counted.named[0] === first && counted.named[1] === second, `the status names both actors (${counted.named.join(', ')})`);
  check(true, `the page has every segment of each actor (${JSON.stringify(counted.perActor)})`);

  // The 3D view: each actor's bones, where the skeleton frame puts them (both roots at the same offset in
  // two_actors.yaml: drawn side by side), each actor's joints in a colour of its own.
  // Each frame draws one actor: the first frame of each may come before the page knew of the other. The
  // page orders actors as it learnt of them, which is the status's order only if a status came first.
  let skeletons = [];
  const drawn = await until(async () => {
    skeletons = await viewerState(() => mocapViewer.skeletons());
    const ofActor = actors.map(([name, bones]) => skeletons.find((s) => s.actor === name && s.bones === bones));
    return skeletons.length === 2 && ofActor.every(Boolean) && ofActor[0].jointColour !== ofActor[1].jointColour
      ? ofActor : null;
  }, 10000, 'both skeletons in the 3D view with a bone per segment, in two colours').catch((e) => {
    throw new TestFailure(`${e.message}; drawn: ${JSON.stringify(skeletons)}`);
  });
  const [one, two] = drawn;
  check(true, `the scene draws ${one.actor} (${one.bones} bones) and ${two.actor} (${two.bones} bones), joints in ${one.jointColour} and ${two.jointColour}`);
  const apart = Math.hypot(...one.root.map((v, i) => v - two.root[i]));
  const moved = drawn.find((s) => s.shift.some((v) => v !== 0));
  check(apart > 0.5 && moved, `they stand apart: roots ${apart.toFixed(2)} m from one another (${moved?.actor} moved by ${JSON.stringify(moved?.shift)})`);
  const note = await viewerState(() => document.getElementById('scene-note').textContent);
  check(note.endsWith(`: ${moved.actor}`), `the scene says which actor it moved aside: "${note}"`);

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
  check(table.length === 2 && actors.every(([name, rows]) => table.some((g) => g.actor === name && g.rows === rows)) &&
    table.every((g) => g.rowsOfOthers === 0),
    `the table groups its rows by actor: ${table.map((g) => `${g.actor} ${g.rows}`).join(', ')}`);
  check(table.every((g) => g.headingShown && g.heading === g.actor), `each group is headed by its actor's name (${table.map((g) => g.heading).join(', ')})`);
  const badges = await viewerState(() => [...document.querySelectorAll('#actors .badge')].map((b) => b.textContent));
  check(badges.length === 2 && badges[0] === `${first}: none` && badges[1] === `${second}: none`, `a calibration badge per actor (${badges.join('; ')})`);
  const choice = await viewerState(() => {
    const select = document.getElementById('command-actor');
    return { hidden: select.hidden, options: [...select.options].map((o) => [o.value, o.textContent]) };
  });
  const offered = JSON.stringify(choice.options);
  check(!choice.hidden && offered === JSON.stringify([['', 'all actors'], [first, first], [second, second]]),
    `the buttons' actor selector offers ${offered}`);

  // Reset heading of the second actor alone: mocapd gets it as Command.actor and writes its file only.
  check(!fs.existsSync(calibrationFile(first)) && !fs.existsSync(calibrationFile(second)), 'no calibration file before');
  await until(() => viewerState(() => mocapViewer.link?.command_readers > 0), 10000, 'mocapd to read mocap/command');
  await page.selectOption('#command-actor', second);
  await page.click('#reset-heading');
  const reset = await until(() => viewerState(() => mocapViewer.commands.find((c) => c.command === 'reset_heading' && c.result !== null)),
    10000, 'the daemon to answer reset heading');
  check(reset.actor === second && reset.result === 'done', `reset heading of ${reset.actor} (command ${reset.id}): ${reset.result}`);
  const logged = await daemon.waitFor(new RegExp(`command ${reset.id} \\(1\\) from writer \\S+: (.*)`), 5000);
  check(logged[1] === 'done', `mocapd logs it: ${logged[0]}`);
  const status = await until(() => viewerState((id) => (mocapViewer.status.last_command_id === id ? mocapViewer.status : null), reset.id),
    5000, 'the status to carry the command');
  check(status.last_command_result === 'done', `ServerStatus.last_command_result of command ${reset.id}: ${status.last_command_result}`);
  check(fs.existsSync(calibrationFile(second)), `${second}'s calibration file is written (${calibrationFile(second)})`);
  check(!fs.existsSync(calibrationFile(first)), `${first}'s is not`);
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
  await chooseAndReset(noActor);
  const refused = await until(() => viewerState((name) => mocapViewer.commands.find((c) => c.actor === name && c.result !== null), noActor),
    10000, `the daemon to answer the command for ${noActor}`);
  check(refused.result === `rejected: no actor '${noActor}'`, `a command for ${noActor} comes back ${refused.result}`);
  const shown = await until(async () => { const m = await message(); return m.text.includes(`no actor '${noActor}'`) ? m : null; },
    5000, 'the page to show the refusal');
  check(shown.error, `the page shows it as an error: "${shown.text}"`);
  check(!fs.existsSync(calibrationFile(first)), `${first}'s calibration file is still not written`);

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
  check(fs.existsSync(calibrationFile(first)), `now ${first}'s calibration file is written too`);

  const images = await viewerState(() => document.images.length);
  check(images === 0, `every name stayed text: no image in the document (${images})`);
  check(pageErrors.length === 0, `no errors in the page (${pageErrors.join('; ')})`);
  await context.close();
  const codes = { sims: await Promise.all(sims.map((p) => p.stop())), web: await viewer.stop(), mocapd: await daemon.stop() };
  check(codes.sims.every((c) => c === 0) && codes.web === 0 && codes.mocapd === 0,
    `every process exits 0 on SIGTERM (${JSON.stringify(codes)})`);
  const left = leftBehind(shmFilesOf(domain).filter((f) => !shmBefore.has(f)));
  check(left.length === 0, `no Fast DDS files of domain ${domain} left in /dev/shm (${left.join(' ')})`);
  fs.rmSync(tmp, { recursive: true, force: true });
});
