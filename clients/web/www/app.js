// SPDX-License-Identifier: MIT
// The page's state, its WebSocket to mocap-web (reconnecting by itself) and the tables and buttons.
// Everything the page knows is in window.mocapViewer, which the browser test reads. Every name in a message
// (actors, segments, sensors, servers, texts) comes from the network: it reaches the document as text
// (textContent, dataset) only, and keys objects without a prototype.
import { SkeletonScene } from './scene.js';
import { JointPlot } from './plot.js';

const DEG = 180 / Math.PI;
const REJECTING_S = 2; // a sensor whose rejected count grew within this many seconds shows as rejecting
const SILENCE_S = 5; // no message for this long on an open socket: reconnect

const state = {
  connected: false,
  connects: 0, // sockets opened so far (1 + reconnections)
  frames: 0, // frame messages received, over every connection
  lastFrame: null,
  lastFrameAt: 0, // page clock, s
  hello: null,
  link: null, // mocap-web's view of DDS: matched writers, frames in and out
  status: null, // the latest ServerStatus
  server: null,
  calibration: null, // the first actor's: none, hold_pose, await_bend, done or failed
  actors: [], // per actor: { actor, calibration, calibration_message }
  segments: Object.create(null), // segment → what the table shows
  sensors: Object.create(null), // sensor id → { segment, stale, staleInFrame, staleInStatus, rate_hz, rejecting, calibrated }
  commands: [], // { id, command, argument, result } per command sent
  tokenOffered: false, // the page had an access token (#token=...) to offer
  errors: [],
  webgl: true,
  hasPositions: false,
  /** Copy of the latest bone positions, for comparing two moments. */
  snapshot() {
    return Object.fromEntries(Object.entries(this.segments)
      .map(([name, s]) => [name, { position: [...s.position], end: [...s.end] }]));
  },
  staleSensors() {
    return Object.entries(this.sensors).filter(([, s]) => s.stale).map(([id]) => id);
  },
};
window.mocapViewer = state;

const $ = (id) => document.getElementById(id);
const now = () => performance.now() / 1000;
let scene = null;
try {
  scene = new SkeletonScene($('scene'));
} catch (e) {
  state.webgl = false;
  $('scene-note').textContent = `no 3D view: ${e.message}`;
}
const plot = new JointPlot($('plot'), $('plot-legend'));
const plotted = new Set(['thigh_l', 'shank_l', 'shank_r']);

// ---- connection ---------------------------------------------------------------------------------------
// The access token (mocap-web --token) comes in the URL's fragment, which no request carries (neither to
// mocap-web nor in a Referer); it is kept for this tab only, taken out of the address bar, and offered as a
// WebSocket subprotocol, which no access log records.
const TOKEN_KEY = 'mocap-web-token';
function accessToken() {
  const m = location.hash.match(/(?:^#|&)token=([A-Za-z0-9._~-]+)/);
  if (m) {
    sessionStorage.setItem(TOKEN_KEY, m[1]);
    history.replaceState(null, '', location.pathname + location.search);
  }
  return sessionStorage.getItem(TOKEN_KEY);
}
const token = accessToken();
state.tokenOffered = Boolean(token);
const subprotocols = token ? ['mocap-web', `mocap-token.${token}`] : ['mocap-web'];

let socket = null;
let retryMs = 250;
let lastMessageAt = 0;

function connect() {
  setBadge('connection', 'connecting', 'connecting');
  const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`, subprotocols);
  socket = ws;
  let opened = false;
  ws.onopen = () => {
    opened = true;
    state.connected = true;
    state.connects += 1;
    retryMs = 250;
    lastMessageAt = now();
    setBadge('connection', 'open', 'mocap-web: connected');
    updateButtons();
  };
  ws.onmessage = (event) => {
    lastMessageAt = now();
    try {
      handle(JSON.parse(event.data));
    } catch (e) {
      state.errors.push(String(e));
    }
  };
  ws.onclose = () => {
    if (socket !== ws) return;
    state.connected = false;
    socket = null;
    setBadge('connection', 'closed', `mocap-web: ${opened ? 'disconnected' : 'refused or unreachable'}, retrying in ${(retryMs / 1000).toFixed(1)} s`);
    // A browser is not told why a WebSocket was refused; the likely reasons are what the user can fix.
    if (!opened) {
      showMessage(state.tokenOffered
        ? 'mocap-web refused the connection: a wrong access token, too many browsers, or it is not running'
        : 'mocap-web refused the connection: if it runs with --token, open this page as http://HOST:PORT/#token=TOKEN', true);
    }
    setBadge('daemon', 'unknown', 'mocapd: ?');
    updateButtons();
    setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, 4000);
  };
}

setInterval(() => {
  if (socket && state.connected && now() - lastMessageAt > SILENCE_S) socket.close();
  updateDaemonBadge();
}, 1000);

function send(message) {
  if (!socket || !state.connected) return false;
  socket.send(JSON.stringify(message));
  return true;
}

// ---- messages -------------------------------------------------------------------------------------------
function handle(m) {
  switch (m.type) {
    case 'hello':
      state.hello = m;
      break;
    case 'frame':
      onFrame(m);
      break;
    case 'status':
      onStatus(m);
      break;
    case 'link':
      state.link = m;
      updateDaemonBadge();
      break;
    case 'command_sent':
      state.commands.push({ id: m.id, command: m.command, argument: m.argument, result: null });
      showMessage(`${m.command.replace('_', ' ')} sent to ${m.server} (command ${m.id})` +
        (m.command === 'calibrate' ? ': stand still in the pose, then walk' : ''));
      break;
    case 'command_error':
      showMessage(m.message, true);
      break;
    default:
      break;
  }
}

function sensorOf(id) {
  state.sensors[id] ??= { stale: false, staleInFrame: false, staleInStatus: false, rejecting: false };
  return state.sensors[id];
}

function onFrame(f) {
  const t = now();
  state.frames += 1;
  state.lastFrame = f;
  state.lastFrameAt = t;
  for (const s of f.segments) {
    const row = state.segments[s.segment] ?? (state.segments[s.segment] = { rejectedAt: -1e9 });
    if (row.rejected !== undefined && s.rejected > row.rejected) row.rejectedAt = t;
    Object.assign(row, s);
    const sensor = sensorOf(s.sensor_id);
    sensor.segment = s.segment;
    sensor.staleInFrame = s.health === 'stale';
    sensor.stale = sensor.staleInFrame || sensor.staleInStatus;
    sensor.rejecting = t - row.rejectedAt < REJECTING_S;
  }
  if (scene) {
    state.hasPositions = scene.update(f, look);
    $('scene-note').textContent = state.hasPositions || !f.segments.length
      ? '' : 'mocapd sends no positions (no forward kinematics): segment axes shown in a row';
  }
  plot.push(t, f);
  scheduleTable();
}

function look(s) {
  const sensor = state.sensors[s.sensor_id];
  if (s.health === 'stale' || sensor?.stale) return 'stale';
  if (sensor?.rejecting) return 'rejecting';
  return s.health === 'ok' ? 'ok' : 'initialising';
}

function onStatus(st) {
  const previous = state.calibration;
  state.status = st;
  state.server = st.server;
  state.calibration = st.calibration;
  state.actors = st.actors;
  for (const s of st.sensors) {
    const sensor = sensorOf(s.sensor_id);
    Object.assign(sensor, { segment: s.segment, rate_hz: s.rate_hz, calibrated: s.calibrated, staleInStatus: s.stale,
      accepted: s.accepted, last_error: s.last_error,
      rejected: s.rejected_non_finite + s.rejected_out_of_range + s.rejected_stamp_order });
    sensor.stale = sensor.staleInFrame || sensor.staleInStatus;
  }
  for (const c of state.commands) {
    if (c.id === st.last_command_id && c.result === null) {
      c.result = st.last_command_result;
      showMessage(`command ${c.id} (${c.command.replace('_', ' ')}): ${c.result}`, resultKind(c.result));
    }
  }
  drawActors(st.actors);
  if (st.calibration !== previous && st.calibration_message) showMessage(st.calibration_message, st.calibration === 'failed');
  const unknown = st.unknown_sensor_samples ? ` · ${st.unknown_sensor_samples} samples of unknown sensors (last ${st.last_unknown_sensor})` : '';
  $('status-line').textContent = `${st.server}: ${st.sensors.length} sensors` +
    ` · last command ${st.last_command_id}: ${st.last_command_result || '-'}${unknown}`;
  updateDaemonBadge();
  scheduleTable();
}

/** How a command's result reads: accepted and done are news, "not saved: …" a warning, the rest errors. */
function resultKind(result) {
  if (result === 'accepted' || result === 'done') return false;
  return result.startsWith('not saved') ? 'warning' : true;
}

/** One badge per actor with its calibration (its message as the tooltip). */
function drawActors(actors) {
  const badges = actors.map((a) => {
    const el = document.createElement('span');
    el.className = 'badge';
    el.dataset.actor = a.actor;
    el.dataset.state = a.calibration;
    el.textContent = `${a.actor}: ${a.calibration.replace('_', ' ')}`;
    el.title = a.calibration_message;
    return el;
  });
  if (!badges.length) {
    const el = document.createElement('span');
    el.className = 'badge';
    el.dataset.state = 'none';
    el.textContent = 'no actor';
    badges.push(el);
  }
  $('actors').replaceChildren(...badges);
}

function updateDaemonBadge() {
  if (!state.connected) return;
  const writers = state.link ? state.link.status_writers : 0;
  const recent = now() - state.lastFrameAt < 2;
  if (writers > 0 || recent) setBadge('daemon', 'online', `mocapd: ${state.server ?? 'online'}`);
  else setBadge('daemon', 'offline', 'mocapd: not found on the domain');
  const f = state.lastFrame;
  $('frame-info').textContent = f
    ? `${f.actor} · frame ${f.frame} · t ${(f.stamp_ns * 1e-9).toFixed(2)} s · ${f.segments.length} segments${recent ? '' : ' · no new frames'}`
    : 'no frame yet';
}

// ---- table ----------------------------------------------------------------------------------------------
let tableDue = false;
function scheduleTable() {
  if (tableDue) return;
  tableDue = true;
  setTimeout(() => {
    tableDue = false;
    drawTable();
  }, 100);
}

const fmt = (v) => (Number.isFinite(v) ? (v * DEG).toFixed(1) : '-');
const rows = new Map(); // segment → its table row

/** The filter's flags of a segment's latest sample, as the table's "filter" cell shows them. */
function filterFlags(s) {
  return [s.at_rest && 'rest', s.mag_rejected && 'mag', s.accel_gated && 'accel'].filter(Boolean).join(' ') || '-';
}

function drawTable() {
  const body = $('segments').tBodies[0];
  for (const [name, s] of Object.entries(state.segments)) {
    let tr = rows.get(name);
    if (!tr) {
      tr = document.createElement('tr');
      tr.dataset.segment = name;
      // A fixed row (no names in it); the names go in as text below.
      tr.innerHTML = '<td><input type="checkbox"></td><td class="name"></td><td class="sensor"></td>' +
        '<td></td><td></td><td></td><td></td><td></td><td></td><td class="rate"></td><td class="state"></td>' +
        '<td class="flags"></td><td class="counts"></td>';
      rows.set(name, tr);
      const box = tr.querySelector('input');
      box.checked = plotted.has(name);
      box.addEventListener('change', () => (box.checked ? plotted.add(name) : plotted.delete(name)));
      body.appendChild(tr);
    }
    const sensor = state.sensors[s.sensor_id] ?? {};
    const kind = look(s);
    tr.className = kind;
    tr.dataset.stale = String(kind === 'stale');
    const c = tr.cells;
    c[1].textContent = name + (s.calibrated ? '' : ' *');
    c[1].title = s.calibrated ? 'calibrated' : 'not calibrated: the sensor\'s own orientation';
    c[2].textContent = s.sensor_id;
    [s.euler[0], s.euler[1], s.euler[2], s.joint_euler[0], s.joint_euler[1], s.joint_euler[2]].forEach((v, i) => {
      c[3 + i].textContent = fmt(v);
    });
    c[9].textContent = Number.isFinite(sensor.rate_hz) ? sensor.rate_hz.toFixed(0) : '-';
    c[10].textContent = kind;
    c[10].title = sensor.last_error || '';
    c[11].textContent = filterFlags(s);
    c[12].textContent = `${s.accepted} / ${s.rejected}`;
  }
}

function drawPlot() {
  plot.draw([...plotted].filter((n) => state.segments[n]), Number($('plot-component').value),
    Number($('plot-window').value), now());
  requestAnimationFrame(drawPlot);
}
requestAnimationFrame(drawPlot);

// ---- buttons and messages -----------------------------------------------------------------------------
function setBadge(id, dataState, text) {
  const el = $(id);
  el.dataset.state = dataState;
  el.textContent = text;
}

/** `level`: false (news), 'warning' or true (an error). */
function showMessage(text, level = false) {
  const el = $('message');
  el.textContent = text;
  el.classList.toggle('error', level === true);
  el.classList.toggle('warning', level === 'warning');
}

function updateButtons() {
  $('calibrate').disabled = !state.connected;
  $('reset-heading').disabled = !state.connected;
}

$('calibrate').addEventListener('click', () => send({ type: 'command', command: 'calibrate' }));
$('reset-heading').addEventListener('click', () => send({ type: 'command', command: 'reset_heading' }));
updateButtons();
connect();
