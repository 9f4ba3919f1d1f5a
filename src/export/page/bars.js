// ---- The bars --------------------------------------------------------

/** Bar and beat at song time `t`, from the beat grid. */
function showBeat(t) {
  const bars = info.bars;
  if (!bars || !bars.beats || bars.beats.length < 2) return;
  const beats = bars.beats;
  let lo = 0;
  let hi = beats.length - 1;
  if (t < beats[0]) hi = -1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (beats[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  if (hi === state.beatShown) return;
  state.beatShown = hi;
  const per = bars.beats_per_bar || 4;
  const total = Math.floor((beats.length - 1) / per);
  if (hi < 0) {
    ui.bar.textContent = `bar – / ${total}`;
    return;
  }
  const bar = Math.floor(hi / per);
  const beat = hi % per;
  ui.bar.textContent = `bar ${bar + 1} / ${total} · beat ${beat + 1}`;
  [...ui.beats.children].forEach((dot, i) => dot.classList.toggle('on', i === beat));
}

function makeBeatDots() {
  const per = info.bars && info.bars.beats_per_bar;
  if (!per || !info.bars.beats || info.bars.beats.length < 2) {
    ui.bar.hidden = true;
    return;
  }
  for (let i = 0; i < per; i++) {
    const dot = document.createElement('span');
    if (i === 0) dot.className = 'down';
    ui.beats.append(dot);
  }
}

/** Bar numbers as ranges: [9, 10, 11, 12, 15] -> "9-12, 15". */
function ranges(numbers) {
  const out = [];
  for (const n of numbers) {
    const last = out[out.length - 1];
    if (last && last[1] === n - 1) last[1] = n;
    else out.push([n, n]);
  }
  return out.map(([a, b]) => (a === b ? `${a}` : `${a}-${b}`)).join(', ');
}

/**
 * The strip of the dance's bars (its plan's, `info.plan_bars`): a cell a
 * bar, as wide as the bar is long, saying which captured bar it dances;
 * the bars this dance danced again marked, and a line saying which were
 * kept. A click goes to the bar's downbeat.
 */
function makeStrip() {
  const bars = info.plan_bars || [];
  if (bars.length === 0) {
    ui.strip.hidden = true;
    ui.stripLegend.hidden = true;
    return;
  }
  for (const b of bars) {
    const cell = document.createElement('button');
    cell.type = 'button';
    cell.textContent = String(b.bar);
    cell.style.flexGrow = String(Math.max(b.end - b.start, 0.01));
    const how = [`${b.source} bar ${b.source_bar}`];
    if (b.mirrored) how.push('mirrored');
    if (b.again) how.push('danced again');
    cell.title = `Bar ${b.bar}: ${how.join(', ')}`;
    if (b.again) cell.classList.add('again');
    cell.addEventListener('click', () => {
      if (state.clock) state.clock.seek(Math.min(Math.max(b.start, state.start), state.end));
    });
    ui.strip.append(cell);
  }
  const again = bars.filter((b) => b.again).map((b) => b.bar);
  ui.stripLegend.textContent = again.length
    ? `bars ${ranges(again)} danced again, ${bars.length - again.length} kept`
    : `${bars.length} bars`;
}

/** Marks the strip's cell of the bar at song time `t`. */
function showStrip(t) {
  const bars = info.plan_bars || [];
  const at = bars.findIndex((b) => b.start <= t && t < b.end);
  if (at === state.stripShown) return;
  state.stripShown = at;
  [...ui.strip.children].forEach((cell, i) => cell.classList.toggle('on', i === at));
}
