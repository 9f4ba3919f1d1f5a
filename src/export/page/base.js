// The dance page: plays the embedded glTF's animation with the embedded
// song, offline. The animation's time is read from the song's clock on
// every frame, so picture and music cannot drift apart; scrubbing moves the
// song, and the picture follows it.
//
// It plays any glTF with a skinned, animated character (our mannequin is
// one). Everything it needs is in
// the page: the vendored three.js bundle (`dance2gltfVendor`), the facts in
// the `d2g-info` JSON, and the files as base64 in `d2g-*` script elements.
//
// `window.dance2gltf` is a small hook for tests and scripts: `firstFrame`
// (a promise of the first frame shown, in milliseconds since navigation),
// `ready` (a promise of the song and the controls, after it), `seek(t)`,
// `bones()`, `time()`, `play()`, `pause()`, `timings`.
//
// The first frame comes before the song is decoded: the page shows the
// dancer at once, and the song is ready a moment later.
//
// The page's script is these files in turn, in one function: base.js (the
// facts, the page's elements, the hook's promises, the embedded files, text),
// scene.js, clock.js (the song's clock), character.js, player.js, bars.js
// (the bar and beat shown, the strip of the dance's bars), controls.js,
// hook.js and start.js (`src/export/html.rs` joins them). Each uses what
// the ones before it define; functions may call any other's.

const V = globalThis.dance2gltfVendor;
const info = JSON.parse(document.getElementById('d2g-info').textContent);
const el = (id) => document.getElementById(id);
const ui = {
  stage: el('stage'),
  title: el('title'),
  subtitle: el('subtitle'),
  facts: el('facts'),
  play: el('play'),
  scrub: el('scrub'),
  clock: el('clock'),
  bar: el('bar'),
  beats: el('beats'),
  strip: el('strip'),
  stripLegend: el('strip-legend'),
  follow: el('follow'),
  clip: el('clip'),
  downloads: el('downloads'),
  help: el('help'),
  message: el('message'),
};
let resolveFirstFrame;
let rejectFirstFrame;
let resolveReady;
let rejectReady;
const hook = {
  firstFrame: new Promise((resolve, reject) => {
    resolveFirstFrame = resolve;
    rejectFirstFrame = reject;
  }),
  ready: new Promise((resolve, reject) => {
    resolveReady = resolve;
    rejectReady = reject;
  }),
  firstFrameMs: undefined,
};
window.dance2gltf = hook;

// ---- Embedded files -------------------------------------------------

/** The bytes of an embedded file, with its name and media type. */
function embedded(id) {
  const node = el(id);
  if (!node) return null;
  const text = node.textContent.trim();
  let bytes;
  if (typeof Uint8Array.fromBase64 === 'function') {
    bytes = Uint8Array.fromBase64(text);
  } else {
    const raw = atob(text);
    bytes = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  }
  return { bytes, name: node.dataset.name, type: node.dataset.type };
}

// ---- Text -----------------------------------------------------------

/** Minutes and seconds, with tenths. */
function clockText(t) {
  const s = Math.max(0, t);
  const m = Math.floor(s / 60);
  return `${m}:${(s - 60 * m).toFixed(1).padStart(4, '0')}`;
}

function showMessage(text) {
  ui.message.textContent = text;
  ui.message.hidden = false;
}

// Everything from the song (names, tags) goes in as text, never markup.
const title = info.title || info.song || 'Dance';
ui.title.textContent = title;
document.title = info.title ? `${info.title} · dance` : document.title;
ui.subtitle.textContent = [info.artist, info.title ? info.song : null]
  .filter((s) => s)
  .join(' · ');
const facts = [];
if (info.style) facts.push(info.style);
if (info.tempo > 0) facts.push(`${info.tempo.toFixed(1)} BPM`);
if (info.bars && info.bars.beats_per_bar) facts.push(`${info.bars.beats_per_bar} beats a bar`);
if (info.engine) facts.push(`${info.engine} engine, seed ${info.seed}`);
ui.facts.textContent = facts.join(' · ');

/** How long a step stays marked on the floor, seconds. */
const MARK_SECONDS = 3;
