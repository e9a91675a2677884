// The static lab's simulation: heli_lab.wasm (the lab's Rust, the plant and the controller
// linked in) stepped at 1 ms in this worker, paced to the clock. The page talks to it as to
// `heli lab`: commands and downloads as requests ({id, command} / {id, download} / {id, run,
// tables}),
// the live stream as events ({event}) every 50 ms.
'use strict';

const encoder = new TextEncoder();
const decoder = new TextDecoder();
let wasm = null;   // the module's exports
let lab = 0;       // the lab inside it
let dead = null;   // why the simulation stopped for good (a trap in the module)

const now = () => performance.now() / 1000;

// Text into the module's input buffer.
function put(text) {
  const bytes = encoder.encode(text);
  const at = wasm.heli_lab_input(lab, bytes.length);
  new Uint8Array(wasm.memory.buffer, at, bytes.length).set(bytes);
}

// The last answer's text (copied out: the memory may grow on the next call).
function answer() {
  const at = wasm.heli_lab_output_ptr(lab), n = wasm.heli_lab_output_len(lab);
  return decoder.decode(new Uint8Array(wasm.memory.buffer, at, n).slice());
}

// A call of the module: its answer, or {error} when it refused or trapped.
function call(f, ...args) {
  if (dead) return { error: dead };
  try {
    const code = f(lab, ...args);
    const text = answer();
    if (code === 0) return { text };
    return { error: JSON.parse(text).error };
  } catch (e) {
    // A trap (a panic in Rust) leaves the module's state undefined: this lab is over.
    dead = 'the simulation stopped: ' + e;
    self.postMessage({ fatal: dead });
    return { error: dead };
  }
}

async function load() {
  const bytes = await (await fetch('heli_lab.wasm')).arrayBuffer();
  const { instance } = await WebAssembly.instantiate(bytes, {});
  wasm = instance.exports;
  lab = wasm.heli_lab_new();
}

const ready = load().catch((e) => {
  dead = 'the simulation cannot load heli_lab.wasm: ' + e;
  self.postMessage({ fatal: dead });
});

self.onmessage = async (e) => {
  await ready;
  const m = e.data;
  let reply;
  if ('command' in m) {
    put(JSON.stringify(m.command));
    reply = call(wasm.heli_lab_command, now());
  } else if ('download' in m) {
    reply = call(wasm.heli_lab_download, m.download);
  } else if ('run' in m) {
    // A scenario and its signal tables by file name: {csv, lab_record} as heli run writes them.
    put(JSON.stringify({ scenario: m.run, tables: m.tables || {} }));
    const t0 = performance.now();
    reply = call(wasm.heli_lab_run);
    if (reply.text) reply = JSON.parse(reply.text);
    reply.seconds = (performance.now() - t0) / 1000;
  } else {
    reply = { error: 'the worker does not know this request' };
  }
  self.postMessage({ id: m.id, ...reply });
};

ready.then(() => {
  if (dead) return;
  // Stepping: every 4 ms up to the clock (the module steps 1 ms at a time, at most 0.1 s
  // behind); the stream: every 50 ms, as `heli lab` sends it.
  setInterval(() => { if (!dead) call(wasm.heli_lab_advance, now()); }, 4);
  setInterval(() => {
    if (dead) return;
    const r = call(wasm.heli_lab_event);
    if (r.text) self.postMessage({ event: r.text });
  }, 50);
});
