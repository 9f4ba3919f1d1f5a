// ---- Controls -------------------------------------------------------

function togglePlay() {
  if (state.clock.playing()) state.clock.pause();
  else state.clock.play().catch((e) => showMessage(`Cannot play the song: ${e.message}`));
}

function seekBy(dt) {
  const t = Math.min(Math.max(state.clock.time() + dt, state.start), state.end);
  return state.clock.seek(t);
}

function setFollow(on) {
  state.follow = on;
  ui.follow.textContent = on ? 'Follow: on' : 'Follow: off';
  ui.follow.setAttribute('aria-pressed', on ? 'true' : 'false');
  if (on) state.followAt.copy(followPoint(new V.Vector3()));
}

function bindControls() {
  ui.play.addEventListener('click', togglePlay);
  ui.follow.addEventListener('click', () => setFollow(!state.follow));
  el('keys').addEventListener('click', () => {
    ui.help.hidden = !ui.help.hidden;
  });
  ui.scrub.addEventListener('input', () => {
    state.scrubbing = true;
    state.clock.seek(Number(ui.scrub.value));
  });
  ui.scrub.addEventListener('change', () => {
    state.scrubbing = false;
  });
  const frameStep = 1 / (info.fps || 25);
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    switch (e.key) {
      case ' ':
      case 'k':
        togglePlay();
        break;
      case 'ArrowLeft':
        seekBy(e.shiftKey ? -frameStep : -5);
        break;
      case 'ArrowRight':
        seekBy(e.shiftKey ? frameStep : 5);
        break;
      case ',':
        seekBy(-frameStep);
        break;
      case '.':
        seekBy(frameStep);
        break;
      case 'Home':
        state.clock.seek(state.start);
        break;
      case 'End':
        state.clock.seek(state.end);
        break;
      case 'f':
        setFollow(!state.follow);
        break;
      case '?':
        ui.help.hidden = !ui.help.hidden;
        break;
      case 'Escape':
        ui.help.hidden = true;
        break;
      default:
        return;
    }
    e.preventDefault();
  });
}

/**
 * Download links for the dance's files: each a { name, type, bytes } or
 * a { name, type, make } whose bytes are made when it is first asked for.
 */
function offerDownloads(files) {
  for (const file of files) {
    if (!file || !file.name) continue;
    const link = document.createElement('a');
    link.textContent = file.name.replace(/^.*\./, '.');
    link.title = `Download ${file.name}`;
    link.download = file.name;
    link.href = '#';
    link.addEventListener('click', (e) => {
      if (link.dataset.ready) return;
      e.preventDefault();
      try {
        const bytes = file.bytes || file.make();
        link.href = URL.createObjectURL(new Blob([bytes], { type: file.type }));
        link.dataset.ready = 'true';
        link.click();
      } catch (err) {
        showMessage(`Cannot make ${file.name}: ${err.message}`);
      }
    });
    ui.downloads.append(link);
  }
}

/** The BVH download, when the page knows the skeleton's leaves. */
function bvhDownload(model) {
  if (!info.bvh || !info.bvh.name || !globalThis.dance2gltfBvh) return null;
  return {
    name: info.bvh.name,
    type: 'text/plain',
    make: () => {
      const text = globalThis.dance2gltfBvh(model.bytes, info.bvh.leaves || {}, info.fps || 25);
      if (text === null) throw new Error('the file has no skeleton animation');
      return new TextEncoder().encode(text);
    },
  };
}
