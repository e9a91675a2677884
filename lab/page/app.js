// heli lab: the lab's GUI (Run, Controller, Settings) over the simulation's event stream.
'use strict';

const $ = (id) => document.getElementById(id);
const DEG = Math.PI / 180;
// This start's secret: commands carry it, and beyond loopback every request does.
const SECRET = document.querySelector('meta[name="heli-secret"]').content;
let status = null;
let history = [];           // samples of the last 20 s
// The arrow keys: a held key deflects further the longer it is held (full after KEY_RAMP s), a
// released one springs back to the middle, as a stick does.
const KEY_RAMP = 0.5;
const joystick = { x: 0, y: 0, held: { x: 0, y: 0 }, keys: { x: 0, y: 0 }, pad: null, sent: '' };
const dirty = new Set();    // Controller fields the user is editing

// --- commands ---

function say(text, error) {
  const m = $('message');
  m.textContent = text;
  m.className = error ? 'message error' : 'message';
}

// Where the simulation runs: `heli lab` (HTTP, this start's secret) or, in the static lab,
// this page's Web Worker. Both take the same commands and send the same events.
const lab = document.querySelector('meta[name="heli-transport"]').content === 'worker'
  ? workerLab() : serverLab();

function serverLab() {
  return {
    async command(command) {
      const r = await fetch('/command', {
        method: 'POST', headers: { 'Content-Type': 'application/json', 'X-Heli-Secret': SECRET },
        body: JSON.stringify(command),
      });
      const answer = await r.json();
      return r.ok ? {} : { error: answer.error || ('refused: ' + r.status) };
    },
    listen(onEvent) {
      new EventSource('/events?secret=' + SECRET).onmessage = (e) => onEvent(JSON.parse(e.data));
    },
    // The download links are the server's own.
    downloads() {},
  };
}

function workerLab() {
  const worker = new Worker('worker.js');
  const waiting = new Map();
  let next = 0, onEvent = null;
  worker.onmessage = (e) => {
    const m = e.data;
    if (m.event) { if (onEvent) onEvent(JSON.parse(m.event)); return; }
    if (m.fatal) { say(m.fatal, true); return; }
    const done = waiting.get(m.id);
    waiting.delete(m.id);
    if (done) done(m);
  };
  worker.onerror = (e) => say('the simulation stopped: ' + e.message, true);
  const request = (body) => new Promise((resolve) => {
    const id = next++;
    waiting.set(id, resolve);
    worker.postMessage({ id, ...body });
  });
  return {
    request,
    command: (command) => request({ command }),
    listen(f) { onEvent = f; },
    // The files are made in the worker: each link saves what it answers, as a Blob.
    downloads() {
      replayInPage(request);
      for (const [id, what] of [['download', 0], ['download-session-csv', 1], ['download-session-toml', 2]]) {
        const a = $(id);
        a.href = '#';
        a.addEventListener('click', async (e) => {
          if (a.dataset.ready) { delete a.dataset.ready; return; }
          e.preventDefault();
          const r = await request({ download: what });
          if (r.error) { say(r.error, true); return; }
          if (a.href.startsWith('blob:')) URL.revokeObjectURL(a.href);
          a.href = URL.createObjectURL(new Blob([r.text], { type: 'text/plain' }));
          a.dataset.ready = '1';
          a.click();
        });
      }
    },
  };
}
// The static lab runs a replay (session.toml with its session_references.csv, or any scenario
// of the linked models with its tables) in the worker, as heli run would: its results are links.
function replayInPage(request) {
  $('replay-in-page').hidden = false;
  const blob = (name, text) => {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([text], { type: 'text/csv' }));
    a.download = name; a.textContent = name; a.className = 'download';
    return a;
  };
  $('replay-files').addEventListener('change', async (e) => {
    const files = [...e.target.files];
    const scenarios = files.filter((f) => f.name.endsWith('.toml'));
    if (scenarios.length !== 1) { say('replay: choose one .toml and its tables (.csv)', true); return; }
    const tables = {};
    for (const f of files) if (f !== scenarios[0]) tables[f.name] = await f.text();
    const r = await request({ run: await scenarios[0].text(), tables });
    const out = $('replay-result');
    out.replaceChildren();
    if (r.error) { say('replay: ' + r.error, true); return; }
    const stem = scenarios[0].name.replace(/\.toml$/, '');
    out.append(blob(stem + '.csv', r.csv));
    if (r.lab_record) out.append(' + ', blob(r.lab_record[0], r.lab_record[1]));
    say(`replayed ${scenarios[0].name} in ${r.seconds.toFixed(2)} s`);
  });
}
lab.downloads();

async function send(command, field) {
  try {
    const r = await lab.command(command);
    if (r.error) {
      say(r.error, true);
      if (field) field.classList.add('refused');
      return false;
    }
    if (field) field.classList.remove('refused');
    return true;
  } catch (e) {
    say('the lab does not answer: ' + e, true);
    return false;
  }
}

function number(field, label) {
  const text = field.value.trim();
  const x = Number(text);
  if (text === '' || !Number.isFinite(x)) {
    say(`${label}: "${field.value}" is not a number`, true);
    field.classList.add('refused');
    return null;
  }
  return x;
}

// --- pages ---

for (const b of document.querySelectorAll('button.page')) {
  b.addEventListener('click', () => show(b.dataset.page));
}
function show(page) {
  for (const v of document.querySelectorAll('.view')) v.hidden = v.id !== page;
  for (const b of document.querySelectorAll('button.page')) b.classList.toggle('active', b.dataset.page === page);
}
show('run');

$('start').addEventListener('click', () => send({ action: 'start' }).then((ok) => ok && say('START')));
$('stop').addEventListener('click', stop);
function stop() { send({ action: 'stop' }).then((ok) => ok && say('STOP: idle')); }
document.addEventListener('keydown', (e) => {
  if (e.code === 'Space') { e.preventDefault(); stop(); return; }  // as in the lab
  if (document.activeElement && document.activeElement.tagName === 'INPUT') return;
  const k = { ArrowLeft: ['x', -1], ArrowRight: ['x', 1], ArrowUp: ['y', 1], ArrowDown: ['y', -1] }[e.key];
  if (k) { e.preventDefault(); joystick.held[k[0]] = k[1]; }
});
document.addEventListener('keyup', (e) => {
  const k = { ArrowLeft: 'x', ArrowRight: 'x', ArrowUp: 'y', ArrowDown: 'y' }[e.key];
  if (k) joystick.held[k] = 0;
});

$('automatic').addEventListener('click', () => send({ action: 'set_mode', mode: 'automatic' }));
$('manual').addEventListener('click', () => send({ action: 'set_mode', mode: 'manual' }));

for (const [axis, id, label] of [[0, 'ref-phi', 'Phi'], [1, 'ref-psi', 'Psi']]) {
  const field = $(id);
  field.addEventListener('change', () => {
    const x = number(field, label);
    if (x !== null) send({ action: 'set_reference', axis, value: x * DEG }, field);
  });
}
for (const [axis, id, label] of [[0, 'cv-r', 'U_R +'], [1, 'cv-s', 'U_S +']]) {
  const field = $(id);
  field.addEventListener('change', () => {
    const x = number(field, label);
    if (x !== null) send({ action: 'set_control_variable', axis, value: x }, field);
  });
}
for (const [axis, id] of [[0, 'joy-phi'], [1, 'joy-psi']]) {
  $(id).addEventListener('click', () => {
    const on = !(status && status.joystick_tracking[axis]);
    send({ action: 'joystick_tracking', axis, on });
  });
}
$('record').addEventListener('click', () => send({ action: 'record', on: !(status && status.recording) }));
$('clear-error').addEventListener('click', () => send({ action: 'clear_error' }).then((ok) => ok && say('Clear Error')));

const parameterFields = [...document.querySelectorAll('table.parameters input')];
for (const f of parameterFields) f.addEventListener('input', () => dirty.add(f.dataset.name));
$('apply').addEventListener('click', async () => {
  // Every edited field on its own: a refused one stays marked and edited, the others apply.
  const said = [];
  let refused = false;
  for (const f of parameterFields) {
    if (!dirty.has(f.dataset.name)) continue;
    const x = number(f, f.dataset.name);
    if (x === null) { refused = true; said.push($('message').textContent); continue; }
    if (await send({ action: 'set_parameter', name: f.dataset.name, value: x }, f)) {
      dirty.delete(f.dataset.name);
      said.push(`${f.dataset.name} = ${x} applied`);
    } else {
      refused = true;
      said.push($('message').textContent);
    }
  }
  if (said.length) say(said.join('; '), refused);
});
$('load-design').addEventListener('click', () => {
  dirty.clear();
  send({ action: 'load_design' }).then((ok) => ok && say('the shipped design is loaded'));
});
$('apply-start').addEventListener('click', () => {
  const f = $('start-angle');
  const x = number(f, 'phi_H at START');
  if (x !== null) send({ action: 'set_start_angle', value: x * DEG }, f).then((ok) => ok && say('the next START begins at phi_H = ' + x + ' deg'));
});

// --- the joystick: a gamepad, else the pad (mouse) or the arrow keys ---

const pad = $('pad');
function padPosition(e) {
  const r = pad.getBoundingClientRect();
  const clamp = (v) => Math.max(-1, Math.min(1, v));
  joystick.pad = { x: clamp(((e.clientX - r.left) / r.width) * 2 - 1), y: clamp(1 - ((e.clientY - r.top) / r.height) * 2) };
}
pad.addEventListener('pointerdown', (e) => { pad.setPointerCapture(e.pointerId); padPosition(e); });
pad.addEventListener('pointermove', (e) => { if (joystick.pad) padPosition(e); });
pad.addEventListener('pointerup', () => { joystick.pad = null; });

// The sensitivity scales every source's deflection: the pad's and the keys' full travel is
// this fraction of the joystick's (finer references and voltages, Tasks 12.2 and 15).
const sensitivity = () => Number($('sensitivity').value);

function readJoystick() {
  for (const a of ['x', 'y']) {
    const k = joystick.held[a];
    joystick.keys[a] = k ? Math.max(-1, Math.min(1, joystick.keys[a] + k * 0.02 / KEY_RAMP)) : 0;
  }
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter((g) => g) : [];
  let x, y, source;
  if (pads.length) {
    x = pads[0].axes[0] || 0; y = -(pads[0].axes[1] || 0); source = 'gamepad: ' + pads[0].id;
  } else if (joystick.pad) {
    x = joystick.pad.x; y = joystick.pad.y; source = 'mouse';
  } else {
    x = joystick.keys.x; y = joystick.keys.y; source = 'mouse / arrow keys';
  }
  const k = sensitivity();
  joystick.x = Math.max(-1, Math.min(1, x)) * k;
  joystick.y = Math.max(-1, Math.min(1, y)) * k;
  $('joystick-source').textContent = source;
  const text = joystick.x.toFixed(3) + ',' + joystick.y.toFixed(3);
  if (text !== joystick.sent) {
    joystick.sent = text;
    send({ action: 'joystick', x: Number(joystick.x.toFixed(3)), y: Number(joystick.y.toFixed(3)) });
  }
}
setInterval(readJoystick, 20);

// --- the event stream ---

lab.listen((data) => {
  // A new array per message: the charts redraw when it changed.
  const all = data.reset ? data.samples : history.concat(data.samples);
  const t0 = all.length ? all[all.length - 1].t - WINDOW : 0;
  let first = 0;
  while (first < all.length && all[first].t < t0) first++;
  history = all.slice(first);
  status = data.status;
  if (status) update(status);
});

function update(s) {
  $('clock').textContent = 't = ' + s.t.toFixed(3) + ' s';
  $('rtf').textContent = s.running ? `real time x${s.real_time_factor.toFixed(2)}, overruns ${s.overruns}` : 'stopped';
  $('mode').textContent = s.mode === 'idle' ? 'idle' : s.mode;
  $('automatic').classList.toggle('active', s.mode === 'automatic');
  $('manual').classList.toggle('active', s.mode === 'manual');
  $('joy-phi').classList.toggle('active', s.joystick_tracking[0]);
  $('joy-psi').classList.toggle('active', s.joystick_tracking[1]);
  $('record').classList.toggle('active', s.recording);
  $('recorded').textContent = s.recorded_rows + ' samples' + (s.recording ? ' (recording)' : '');
  $('replay-verdict').textContent = s.replay_differs
    ? `(the replay differs in ${s.replay_differs}: session.toml lists them)` : '(the replay reproduces the session)';
  const tripped = s.tripped[0] || s.tripped[1];
  $('error-banner').hidden = !tripped;
  const error = (axis) => `Over Current Error at t = ${(s.tripped_at[axis] ?? s.t).toFixed(3)} s`;
  $('error-banner').textContent = [0, 1].filter((a) => s.tripped[a])
    .map((a) => (a ? 'Rear motor: ' : 'Main motor: ') + error(a)).join('; ');
  $('motor-r').textContent = s.tripped[0] ? error(0) : 'OK';
  $('motor-s').textContent = s.tripped[1] ? error(1) : 'OK';
  const n = s.now;
  if (n) {
    $('u-r').textContent = n.U_R.toFixed(3); $('u-s').textContent = n.U_S.toFixed(3);
    $('u-r-applied').textContent = n.U_R_applied.toFixed(3); $('u-s-applied').textContent = n.U_S_applied.toFixed(3);
    $('i-r').textContent = n.i_R.toFixed(3); $('i-s').textContent = n.i_S.toFixed(3);
    $('phi').textContent = (n.phi / DEG).toFixed(2); $('psi').textContent = (n.psi / DEG).toFixed(2);
  }
  for (const [axis, id] of [[0, 'fig-phi'], [1, 'fig-psi']]) {
    const cells = $(id).cells, f = s.figures[axis];
    const seconds = (x) => (x === null ? '\u2013' : x.toFixed(3) + ' s');
    const text = !f ? ['', '', '', '', ''] : [
      `${(f.initial / DEG).toFixed(1)} \u2192 ${(f.target / DEG).toFixed(1)} at ${f.since.toFixed(2)} s`,
      seconds(f.rise_time),
      f.overshoot_percent === null ? '\u2013' : f.overshoot_percent.toFixed(1) + ' %',
      seconds(f.settling_time === null ? null : f.settling_time - f.since),
      (f.steady_state_error / DEG).toFixed(2) + ' deg',
    ];
    text.forEach((t, i) => { cells[i + 1].textContent = t; });
  }
  // The references as the lab has them (Automatic takes over from the present angles).
  for (const [axis, id] of [[0, 'ref-phi'], [1, 'ref-psi']]) {
    const f = $(id), text = String(+(s.reference[axis] / DEG).toFixed(2));
    if (document.activeElement !== f && f.value !== text) f.value = text;
  }
  for (const [axis, id] of [[0, 'cv-r'], [1, 'cv-s']]) {
    const f = $(id), text = String(s.control_variables[axis]);
    if (document.activeElement !== f && f.value !== text && !f.classList.contains('refused')) f.value = text;
  }
  for (const [name, value] of s.parameters) {
    const f = $('p-' + name);
    if (f && !dirty.has(name) && document.activeElement !== f) f.value = String(value);
  }
  if (s.message && !$('message').textContent) say(s.message, s.message.startsWith('the simulation stopped'));
}

// --- drawing ---

// A canvas drawn at its laid-out size in device pixels (sharp on HiDPI screens, resized with
// the window); the context works in CSS pixels.
function fit(canvas) {
  const r = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth)), h = Math.max(1, Math.round(canvas.clientHeight));
  if (canvas.width !== Math.round(w * r) || canvas.height !== Math.round(h * r)) {
    canvas.width = Math.round(w * r); canvas.height = Math.round(h * r);
  }
  const g = canvas.getContext('2d');
  g.setTransform(r, 0, 0, r, 0, 0);
  g.clearRect(0, 0, w, h);
  return { g, w, h };
}

// The charts: uPlot (vendored), the last 20 s against the simulation's time, with a legend
// that shows each line's style and value under the cursor.
const WINDOW = 20;
const LIMITS = { U_R: 16, U_S: 8 };  // the bridge's voltage limits (Table 1.1)
const dashed = [6, 4], dotted = [2, 3];
function line(label, stroke, get, dash) { return { label, stroke, get, dash, width: 1.5 }; }
const CHARTS = [
  {
    id: 'chart-angles', height: 200, unit: 'deg',
    series: [
      line('Phi desired [deg]', '#2f64c0', (p) => p.phi_desired / DEG, dashed),
      line('Phi actual [deg]', '#2f64c0', (p) => p.phi / DEG),
      line('Psi desired [deg]', '#2a8f3a', (p) => p.psi_desired / DEG, dashed),
      line('Psi actual [deg]', '#2a8f3a', (p) => p.psi / DEG),
    ],
  },
  {
    id: 'chart-motors', height: 200, unit: 'V, A', range: [-20, 20],
    series: [
      line('U_R applied [V]', '#0b2a5b', (p) => p.U_R_applied),
      line('U_R asked [V]', '#0b2a5b', (p) => p.U_R, dashed),
      line('U_S applied [V]', '#7a3db8', (p) => p.U_S_applied),
      line('U_S asked [V]', '#7a3db8', (p) => p.U_S, dashed),
      line('i_R [A]', '#b3261e', (p) => p.i_R),
      line('i_S [A]', '#d98a00', (p) => p.i_S),
    ],
    // The limits as lines of their own.
    limits: [['U_R', '#0b2a5b'], ['U_S', '#7a3db8']],
  },
];
let paused = false, drawn = null;

function makeChart(c) {
  const box = $(c.id);
  const series = [{ label: 't [s]', value: (u, v) => (v == null ? '' : v.toFixed(3)) }];
  for (const s of c.series) {
    series.push({ label: s.label, stroke: s.stroke, width: s.width, dash: s.dash,
                  value: (u, v) => (v == null ? '' : v.toFixed(2)) });
  }
  // The limits: a legend entry each (no data), their lines drawn across the plot.
  for (const [name, stroke] of c.limits || []) {
    series.push({ label: `\u00b1${LIMITS[name]} V (${name} limit)`, stroke, width: 1, dash: dotted,
                  limit: true, value: () => '' });
  }
  const limitLines = (u) => {
    const g = u.ctx, r = window.devicePixelRatio || 1;
    g.save();
    g.setLineDash(dotted.map((x) => x * r)); g.lineWidth = r;
    for (const [name, stroke] of c.limits || []) {
      for (const v of [LIMITS[name], -LIMITS[name]]) {
        const y = u.valToPos(v, 'y', true);
        g.strokeStyle = stroke; g.beginPath(); g.moveTo(u.bbox.left, y); g.lineTo(u.bbox.left + u.bbox.width, y); g.stroke();
      }
    }
    g.restore();
  };
  const options = {
    width: Math.max(200, box.clientWidth), height: c.height,
    series,
    scales: { x: { time: false }, y: c.range ? { range: c.range } : { auto: true } },
    axes: [{ label: 't [s]', size: 40 }, { label: c.unit, size: 50 }],
    legend: { markers: { dash: (u, i) => (u.series[i].limit ? 'dotted' : u.series[i].dash ? 'dashed' : 'solid') } },
    cursor: { drag: { x: false, y: false } },
    hooks: { draw: [limitLines] },
  };
  const plot = new uPlot(options, [[], ...series.slice(1).map(() => [])], box);
  new ResizeObserver(() => plot.setSize({ width: Math.max(200, box.clientWidth), height: c.height })).observe(box);
  return plot;
}
const plots = typeof uPlot === 'undefined' ? [] : CHARTS.map(makeChart);

function drawCharts() {
  if (paused || drawn === history || !plots.length) return;
  drawn = history;
  const t = history.map((p) => p.t);
  CHARTS.forEach((c, k) => {
    const columns = [t, ...c.series.map((s) => history.map(s.get))];
    for (const _ of c.limits || []) columns.push(t.map(() => null));
    const end = t.length ? t[t.length - 1] : 0;
    plots[k].batch(() => {
      plots[k].setData(columns, false);
      plots[k].setScale('x', { min: Math.max(0, end - WINDOW), max: Math.max(WINDOW, end) });
    });
  });
}
$('pause').addEventListener('click', () => {
  paused = !paused;
  $('pause').textContent = paused ? 'Resume' : 'Pause';
  $('pause').classList.toggle('active', paused);
  drawCharts();
});

// The helicopter as it stands: positive phi_H lowers the main rotor (at 0 V it rests on the
// +60 deg stop); phi_V is drawn counter-clockwise seen from above.
const STOP_H = 60, STOP_V = 170;
function drawing() {
  const { g, w, h } = fit($('drawing'));
  const n = status && status.now;
  const phi = n ? n.phi : 0, psi = n ? n.psi : 0;
  const ink = '#333', beam = '#0b2a5b', rotor = '#2f64c0', stop = '#b3261e';
  const label = (text, x, y, align) => { g.fillStyle = ink; g.textAlign = align || 'left'; g.fillText(text, x, y); };
  g.font = '12px sans-serif'; g.lineCap = 'round';

  // Side view, main rotor to the right: the beam turns about the pivot by phi_H.
  const cx = w * 0.27, cy = h * 0.5, L = Math.min(w * 0.2, h * 0.42);
  label('side view: phi_H = ' + (phi / DEG).toFixed(1) + ' deg', 10, 16);
  const along = (r, a) => [cx + r * Math.cos(a), cy + r * Math.sin(a)];
  g.strokeStyle = stop; g.setLineDash([4, 4]); g.lineWidth = 1;
  for (const a of [STOP_H, -STOP_H]) {
    const [x, y] = along(0.8 * L, a * DEG);
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(x, y); g.stroke();
    label(`stop ${a > 0 ? '+' : '\u2212'}${STOP_H}\u00b0`, x + 4, y + (a > 0 ? 0 : 10));
  }
  g.setLineDash([]);
  g.fillStyle = '#777'; g.fillRect(cx - 5, cy, 10, h - cy - 4);  // the stand
  const front = along(L, phi), back = along(-0.75 * L, phi);
  g.strokeStyle = beam; g.lineWidth = 5;
  g.beginPath(); g.moveTo(...back); g.lineTo(...front); g.stroke();
  // The counterweight on its arm below the pivot, turning with the beam.
  const down = [cx - 0.35 * L * Math.sin(phi), cy + 0.35 * L * Math.cos(phi)];
  g.lineWidth = 3; g.beginPath(); g.moveTo(cx, cy); g.lineTo(...down); g.stroke();
  g.fillStyle = '#555'; g.beginPath(); g.arc(...down, 7, 0, 2 * Math.PI); g.fill();
  label('counterweight', down[0] + 10, down[1] + 4);
  // The main rotor: its disc across the beam's end; the rear rotor: a disc in the beam's plane.
  const nx = Math.sin(phi), ny = -Math.cos(phi);
  g.strokeStyle = rotor; g.lineWidth = 4;
  g.beginPath(); g.moveTo(front[0] - 0.22 * L * Math.cos(phi) + 6 * nx, front[1] - 0.22 * L * Math.sin(phi) + 6 * ny);
  g.lineTo(front[0] + 0.22 * L * Math.cos(phi) + 6 * nx, front[1] + 0.22 * L * Math.sin(phi) + 6 * ny); g.stroke();
  const [mx, my] = along(L + 0.3 * L, phi);
  label('main rotor (U_R)', mx, my + 4, Math.cos(phi) > 0.3 ? 'left' : 'center');
  g.lineWidth = 3; g.beginPath(); g.arc(back[0], back[1], 0.1 * L, 0, 2 * Math.PI); g.stroke();
  label('rear rotor (U_S)', back[0], back[1] + 0.1 * L + 14, 'center');
  g.fillStyle = ink; g.beginPath(); g.arc(cx, cy, 3, 0, 2 * Math.PI); g.fill();

  // Top view: the beam about the vertical axis by phi_V, the stops at +-170 deg behind.
  const tx = w * 0.75, ty = h * 0.55, R = Math.min(w * 0.15, h * 0.36);
  label('top view: phi_V = ' + (psi / DEG).toFixed(1) + ' deg', w * 0.55, 16);
  const at = (r, a) => [tx - r * Math.sin(a), ty - r * Math.cos(a)];
  g.strokeStyle = '#bbb'; g.lineWidth = 1; g.beginPath(); g.arc(tx, ty, R, 0, 2 * Math.PI); g.stroke();
  g.strokeStyle = stop; g.lineWidth = 2;
  for (const a of [STOP_V, -STOP_V]) {
    const [x0, y0] = at(R - 8, a * DEG), [x1, y1] = at(R + 8, a * DEG);
    g.beginPath(); g.moveTo(x0, y0); g.lineTo(x1, y1); g.stroke();
  }
  label(`stops \u00b1${STOP_V}\u00b0`, tx, ty + R + 16, 'center');
  const tip = at(R, psi), tail = at(-0.75 * R, psi);
  g.strokeStyle = beam; g.lineWidth = 5; g.beginPath(); g.moveTo(...tail); g.lineTo(...tip); g.stroke();
  g.strokeStyle = rotor; g.lineWidth = 2; g.beginPath(); g.arc(...tip, 0.22 * R, 0, 2 * Math.PI); g.stroke();
  label('main rotor', tip[0], tip[1] - 0.22 * R - 4, 'center');
  g.lineWidth = 3; g.beginPath();
  g.moveTo(tail[0] - 0.12 * R * Math.cos(psi), tail[1] + 0.12 * R * Math.sin(psi));
  g.lineTo(tail[0] + 0.12 * R * Math.cos(psi), tail[1] - 0.12 * R * Math.sin(psi)); g.stroke();
  label('rear rotor', tail[0] + 0.12 * R + 4, tail[1] + 4);
  g.lineWidth = 1; g.textAlign = 'left';
}

function padDrawing() {
  const { g, w, h } = fit(pad);
  g.strokeStyle = '#bbb'; g.beginPath(); g.moveTo(w / 2, 0); g.lineTo(w / 2, h); g.moveTo(0, h / 2); g.lineTo(w, h / 2); g.stroke();
  // The deflection sent, on the scale of the pad's travel.
  const k = sensitivity();
  g.fillStyle = '#2f64c0'; g.beginPath();
  g.arc((joystick.x / k + 1) / 2 * w, (1 - joystick.y / k) / 2 * h, 8, 0, 2 * Math.PI); g.fill();
  g.fillStyle = '#555'; g.font = '11px sans-serif'; g.textAlign = 'left';
  const range = status ? status.joystick_range : null;
  if (range) {
    g.fillText(`Phi ±${(k * range[0] / DEG).toFixed(1)}°, U_R ±${(k * range[2]).toFixed(1)} V`, 4, 12);
    g.fillText(`Psi ±${(k * range[1] / DEG).toFixed(1)}°, U_S ±${(k * range[3]).toFixed(1)} V`, 4, h - 4);
  }
}

function frame() {
  drawCharts();
  drawing();
  padDrawing();
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
