// heli lab: the lab's GUI (Run, Controller, Settings) over the simulation's event stream.
'use strict';

const $ = (id) => document.getElementById(id);
const DEG = Math.PI / 180;
// This start's secret: commands carry it, and beyond loopback every request does.
const SECRET = document.querySelector('meta[name="heli-secret"]').content;
let status = null;
let history = [];           // samples of the last 20 s
const joystick = { x: 0, y: 0, keys: { x: 0, y: 0 }, pad: null, sent: '' };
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
  if (k) { e.preventDefault(); joystick.keys[k[0]] = k[1]; }
});
document.addEventListener('keyup', (e) => {
  const k = { ArrowLeft: 'x', ArrowRight: 'x', ArrowUp: 'y', ArrowDown: 'y' }[e.key];
  if (k) joystick.keys[k] = 0;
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

function readJoystick() {
  const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter((g) => g) : [];
  let x, y, source;
  if (pads.length) {
    x = pads[0].axes[0] || 0; y = -(pads[0].axes[1] || 0); source = 'gamepad: ' + pads[0].id;
  } else if (joystick.pad) {
    x = joystick.pad.x; y = joystick.pad.y; source = 'mouse';
  } else {
    x = joystick.keys.x; y = joystick.keys.y; source = 'mouse / arrow keys';
  }
  joystick.x = Math.max(-1, Math.min(1, x));
  joystick.y = Math.max(-1, Math.min(1, y));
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
  if (data.reset) history = [];
  history.push(...data.samples);
  if (history.length) {
    const t0 = history[history.length - 1].t - 20;
    while (history.length && history[0].t < t0) history.shift();
  }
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
  for (const [name, value] of s.parameters) {
    const f = $('p-' + name);
    if (f && !dirty.has(name) && document.activeElement !== f) f.value = String(value);
  }
  if (s.message && !$('message').textContent) say(s.message, s.message.startsWith('the simulation stopped'));
}

// --- drawing ---

function chart(canvas, series, unit) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  g.clearRect(0, 0, w, h);
  if (!history.length) return;
  const t1 = history[history.length - 1].t, t0 = t1 - 20;
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const p of history) { const v = s.get(p); lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (hi - lo < 1e-6) { hi += 1; lo -= 1; }
  const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
  const X = (t) => ((t - t0) / 20) * (w - 50) + 45, Y = (v) => h - 15 - ((v - lo) / (hi - lo)) * (h - 25);
  g.strokeStyle = '#ccc'; g.fillStyle = '#444'; g.font = '11px sans-serif';
  for (let k = 0; k <= 4; k++) {
    const v = lo + (k / 4) * (hi - lo);
    g.beginPath(); g.moveTo(45, Y(v)); g.lineTo(w, Y(v)); g.stroke();
    g.fillText(v.toFixed(1), 2, Y(v) + 4);
  }
  g.fillText(unit + ', last 20 s', 50, 12);
  let lx = 160;
  for (const s of series) {
    g.strokeStyle = s.color; g.setLineDash(s.dash || []); g.beginPath();
    history.forEach((p, i) => { const x = X(p.t), y = Y(s.get(p)); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
    g.stroke(); g.setLineDash([]);
    g.fillStyle = s.color; g.fillText(s.label, lx, 12); lx += 90;
  }
}

function drawing() {
  const c = $('drawing'), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  const n = status && status.now;
  const phi = n ? n.phi : 0, psi = n ? n.psi : 0;
  g.font = '12px sans-serif'; g.fillStyle = '#333';
  // Side view: the beam about the horizontal axis, stops at +-60 deg.
  g.fillText('side view: phi_H = ' + (phi / DEG).toFixed(1) + ' deg', 20, 16);
  const cx = 180, cy = 120, L = 130;
  g.strokeStyle = '#999'; g.setLineDash([4, 4]);
  for (const a of [60, -60]) { g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + 150 * Math.cos(a * DEG), cy - 150 * Math.sin(a * DEG)); g.stroke(); }
  g.setLineDash([]);
  g.fillStyle = '#555'; g.fillRect(cx - 6, cy, 12, 90);
  g.strokeStyle = '#0b2a5b'; g.lineWidth = 5; g.beginPath();
  g.moveTo(cx - 0.6 * L * Math.cos(phi), cy + 0.6 * L * Math.sin(phi)); g.lineTo(cx + L * Math.cos(phi), cy - L * Math.sin(phi)); g.stroke();
  g.lineWidth = 1; g.fillStyle = '#2f64c0';
  g.beginPath(); g.arc(cx + L * Math.cos(phi), cy - L * Math.sin(phi), 9, 0, 2 * Math.PI); g.fill();
  // Top view: the beam about the vertical axis, stops at +-170 deg.
  g.fillStyle = '#333'; g.fillText('top view: phi_V = ' + (psi / DEG).toFixed(1) + ' deg', 400, 16);
  const tx = 540, ty = 120, R = 80;
  g.strokeStyle = '#999'; g.beginPath(); g.arc(tx, ty, R, 0, 2 * Math.PI); g.stroke();
  g.strokeStyle = '#b3261e';
  for (const a of [170, -170]) { g.beginPath(); g.moveTo(tx + (R - 8) * Math.sin(a * DEG), ty - (R - 8) * Math.cos(a * DEG)); g.lineTo(tx + (R + 8) * Math.sin(a * DEG), ty - (R + 8) * Math.cos(a * DEG)); g.stroke(); }
  g.strokeStyle = '#0b2a5b'; g.lineWidth = 5; g.beginPath();
  g.moveTo(tx - 0.5 * R * Math.sin(psi), ty + 0.5 * R * Math.cos(psi)); g.lineTo(tx + R * Math.sin(psi), ty - R * Math.cos(psi)); g.stroke();
  g.lineWidth = 1;
}

function padDrawing() {
  const g = pad.getContext('2d'), w = pad.width, h = pad.height;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = '#bbb'; g.beginPath(); g.moveTo(w / 2, 0); g.lineTo(w / 2, h); g.moveTo(0, h / 2); g.lineTo(w, h / 2); g.stroke();
  g.fillStyle = '#2f64c0'; g.beginPath();
  g.arc((joystick.x + 1) / 2 * w, (1 - joystick.y) / 2 * h, 8, 0, 2 * Math.PI); g.fill();
}

function frame() {
  chart($('chart-angles'), [
    { label: 'PHI desired', color: '#2f64c0', dash: [5, 4], get: (p) => p.phi_desired / DEG },
    { label: 'PHI actual', color: '#2f64c0', get: (p) => p.phi / DEG },
    { label: 'PSI desired', color: '#2a8f3a', dash: [5, 4], get: (p) => p.psi_desired / DEG },
    { label: 'PSI actual', color: '#2a8f3a', get: (p) => p.psi / DEG },
  ], 'deg');
  chart($('chart-motors'), [
    { label: 'U_R [V]', color: '#0b2a5b', get: (p) => p.U_R },
    { label: 'U_S [V]', color: '#7a3db8', get: (p) => p.U_S },
    { label: 'i_R [A]', color: '#b3261e', get: (p) => p.i_R },
    { label: 'i_S [A]', color: '#d98a00', get: (p) => p.i_S },
  ], 'V, A');
  drawing();
  padDrawing();
  requestAnimationFrame(frame);
}
requestAnimationFrame(frame);
