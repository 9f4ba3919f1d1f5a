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
'use strict';
(() => {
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

  // ---- Scene ----------------------------------------------------------

  const renderer = new V.WebGLRenderer({ canvas: el('view'), antialias: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.outputColorSpace = V.SRGBColorSpace;
  renderer.toneMapping = V.NeutralToneMapping;
  // Shadows and the floor come after the first frame (see `finishStage`).
  renderer.shadowMap.enabled = false;
  renderer.shadowMap.type = V.PCFShadowMap;
  const scene = new V.Scene();
  scene.background = new V.Color(0x24272d);
  const camera = new V.PerspectiveCamera(35, 1, 0.05, 500);
  const controls = new V.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;
  controls.dampingFactor = 0.12;
  scene.add(new V.HemisphereLight(0xf2f4f8, 0x3a3c40, 1.6));
  const key = new V.DirectionalLight(0xffffff, 2.2);
  key.castShadow = true;
  key.shadow.mapSize.set(1024, 1024);
  key.shadow.bias = -0.0005;
  scene.add(key, key.target);
  const rim = new V.DirectionalLight(0xc8d4ff, 0.8);
  scene.add(rim);

  function resize() {
    const w = ui.stage.clientWidth || 1;
    const h = ui.stage.clientHeight || 1;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', () => {
    resize();
    draw();
  });

  // ---- The song's clock -----------------------------------------------

  /**
   * The time everything follows: the song's playback position, seconds
   * into the song file. Without a song, the wall clock.
   */
  function songClock(file, start, end) {
    if (!file) {
      let at = start;
      let since = null;
      const now = () => performance.now() / 1000;
      return {
        audio: null,
        time: () => (since === null ? at : Math.min(end, at + now() - since)),
        playing: () => since !== null,
        play() {
          if (this.time() >= end) at = start;
          since = now();
          return Promise.resolve();
        },
        pause() {
          at = this.time();
          since = null;
        },
        seek(t) {
          at = t;
          if (since !== null) since = now();
          return Promise.resolve();
        },
      };
    }
    const audio = new Audio();
    audio.preload = 'auto';
    // A loop's music plays round and round with it.
    audio.loop = Boolean(info.looped);
    audio.src = URL.createObjectURL(new Blob([file.bytes], { type: file.type }));
    const seeked = () =>
      new Promise((resolve) => {
        if (!audio.seeking) return resolve();
        audio.addEventListener('seeked', () => resolve(), { once: true });
      });
    return {
      audio,
      time: () => audio.currentTime,
      playing: () => !audio.paused && !audio.ended,
      async play() {
        if (audio.currentTime >= end - 1e-3 || audio.currentTime < start) {
          audio.currentTime = start;
          await seeked();
        }
        await audio.play();
      },
      pause() {
        audio.pause();
      },
      async seek(t) {
        audio.currentTime = t;
        await seeked();
      },
      loaded: () =>
        new Promise((resolve, reject) => {
          if (audio.readyState >= 1) return resolve();
          audio.addEventListener('loadedmetadata', () => resolve(), { once: true });
          audio.addEventListener('error', () => reject(new Error('the song cannot be played')), {
            once: true,
          });
        }),
    };
  }

  // ---- The character --------------------------------------------------

  /** An embedded glTF file parsed by `loader`. */
  function parse(loader, file) {
    const bytes = file.bytes;
    const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
    return new Promise((resolve, reject) => loader.parse(buffer, '', resolve, reject));
  }

  /**
   * The character and its dance, parsed by three.js's glTF loader:
   * { root, mixer, clips, parser, vrm }. With `animation` (a VRM Animation),
   * the model is a VRM avatar that three-vrm loads and the animation's one
   * clip is made for it.
   */
  async function loadCharacter(model, animation) {
    const loader = new V.GLTFLoader();
    if (!animation) {
      const gltf = await parse(loader, model);
      return {
        root: gltf.scene,
        mixer: new V.AnimationMixer(gltf.scene),
        clips: gltf.animations,
        parser: gltf.parser,
        vrm: null,
      };
    }
    loader.register((parser) => new V.VRMLoaderPlugin(parser));
    loader.register((parser) => new V.VRMAnimationLoaderPlugin(parser));
    const gltf = await parse(loader, model);
    const vrm = gltf.userData.vrm;
    if (!vrm) throw new Error(`${model.name} is not a VRM avatar`);
    const motion = await parse(loader, animation);
    const vrmAnimation = (motion.userData.vrmAnimations || [])[0];
    if (!vrmAnimation) throw new Error(`${animation.name} is not a VRM Animation`);
    // VRM 0.x avatars face -Z: turn them to face +Z as VRM 1.0 does.
    V.VRMUtils.rotateVRM0(vrm);
    const clip = V.createVRMAnimationClip(vrmAnimation, vrm);
    clip.name = info.clip || 'dance';
    return { root: vrm.scene, mixer: new V.AnimationMixer(vrm.scene), clips: [clip], parser: gltf.parser, vrm };
  }

  /** Every bone of the character, by name, first of a name kept. */
  function bonesOf(root) {
    const bones = new Map();
    root.traverse((o) => {
      if (o.isBone && !bones.has(o.name)) bones.set(o.name, o);
    });
    return bones;
  }

  /** The object of a glTF node (by its index), or null. */
  function nodeObject(character, index) {
    let found = null;
    character.root.traverse((o) => {
      const a = character.parser.associations.get(o);
      if (!found && a && a.nodes === index) found = o;
    });
    return found;
  }

  /** The skeleton's root bone: a bone whose parent is no bone. */
  function rootBone(bones) {
    for (const bone of bones.values()) {
      if (!bone.parent || !bone.parent.isBone) return bone;
    }
    return null;
  }

  // ---- Playing --------------------------------------------------------

  const state = {
    character: null,
    action: null,
    clip: null,
    clock: null,
    start: info.audio_offset || 0,
    end: 0,
    follow: true,
    hips: null,
    followAt: new V.Vector3(),
    lastFrame: 0,
    lastTime: 0,
    marks: null,
    scrubbing: false,
    beatShown: -2,
  };

  /** Seconds into the animation at song time `t`. */
  function animationTime(t) {
    const d = state.clip.duration;
    if (info.looped && d > 0) return (((t - state.start) % d) + d) % d;
    return Math.min(Math.max(t - state.start, 0), d);
  }

  /** Poses the character at song time `t`. */
  function poseAt(t) {
    const action = state.action;
    action.enabled = true;
    action.paused = false;
    action.time = animationTime(t);
    state.character.mixer.update(0);
    // A VRM's humanoid carries its normalised bones' pose to the mesh's.
    if (state.character.vrm) state.character.vrm.update(0);
    state.character.root.updateMatrixWorld(true);
  }

  function selectClip(index) {
    const { mixer, clips } = state.character;
    if (state.action) state.action.stop();
    state.clip = clips[index];
    state.action = mixer.clipAction(state.clip);
    state.action.setLoop(V.LoopOnce, 1);
    state.action.clampWhenFinished = true;
    state.action.play();
    state.end = state.start + state.clip.duration;
    ui.scrub.min = String(state.start);
    ui.scrub.max = String(state.end);
    ui.scrub.step = String(1 / (info.fps || 30));
  }

  /** Where the camera looks when it follows the dancer. */
  function followPoint(out) {
    state.hips.getWorldPosition(out);
    out.y = state.frame.target.y;
    return out;
  }

  /** Frames the character: camera, light and floor sized to it. */
  function frameCharacter() {
    const root = state.character.root;
    poseAt(state.start);
    const box = new V.Box3().setFromObject(root, true);
    const size = box.getSize(new V.Vector3());
    const height = Math.max(size.y, 0.1);
    const floor = box.min.y;
    // How far the dancer travels: the root bone's path, sampled.
    const path = new V.Box3();
    const p = new V.Vector3();
    for (let k = 0; k <= 64; k++) {
      poseAt(state.start + (state.clip.duration * k) / 64);
      path.expandByPoint(state.hips.getWorldPosition(p));
    }
    poseAt(state.start);
    const reach = Math.max(path.max.x - path.min.x, path.max.z - path.min.z);
    const radius = Math.max(3 * height, reach + 1.5 * height);
    const target = box.getCenter(new V.Vector3());
    target.y = floor + 0.5 * height;
    const distance = (0.62 * height) / Math.tan((camera.fov * Math.PI) / 360);
    camera.near = height / 100;
    camera.far = 50 * radius;
    camera.position.set(target.x + 0.35 * distance, target.y + 0.18 * height, target.z + distance);
    controls.target.copy(target);
    controls.maxDistance = 6 * radius;
    controls.minDistance = 0.3 * height;
    camera.updateProjectionMatrix();
    state.frame = { target: target.clone(), height, floor, radius };
    // The floor, a grid on it, and the light's shadow over all of it.
    const floorMesh = new V.Mesh(
      new V.CircleGeometry(radius, 96),
      new V.MeshLambertMaterial({ color: 0x3b3f46 }),
    );
    floorMesh.rotation.x = -Math.PI / 2;
    floorMesh.position.y = floor;
    floorMesh.receiveShadow = true;
    state.floorMesh = floorMesh;
    const cell = height / 3.5;
    const cells = 2 * Math.ceil(radius / cell);
    const grid = new V.GridHelper(cells * cell, cells, 0x555a63, 0x464a52);
    grid.position.set(0, floor + height / 2000, 0);
    grid.material.transparent = true;
    grid.material.opacity = 0.5;
    scene.add(grid);
    key.position.set(target.x + 0.6 * radius, floor + 1.6 * radius, target.z + 0.9 * radius);
    key.target.position.copy(target);
    const cam = key.shadow.camera;
    cam.left = -radius;
    cam.right = radius;
    cam.top = radius;
    cam.bottom = -radius;
    cam.near = 0.1 * radius;
    cam.far = 4 * radius;
    cam.updateProjectionMatrix();
    rim.position.set(target.x - radius, floor + radius, target.z - radius);
    root.traverse((o) => {
      if (o.isMesh) {
        o.castShadow = true;
        o.frustumCulled = false;
      }
    });
    state.followAt.copy(followPoint(new V.Vector3()));
  }

  /**
   * The floor and the shadows: each is a shader program more to compile,
   * which in a browser without a GPU costs more than the rest of the first
   * frame; so they join the scene after it, compiled off the main thread
   * where the browser can.
   */
  async function finishStage() {
    scene.add(state.floorMesh);
    renderer.shadowMap.enabled = true;
    // Off the main thread only where the browser can (asking three.js to
    // otherwise makes it warn).
    if (renderer.extensions.has('KHR_parallel_shader_compile')) await renderer.compileAsync(scene, camera);
    else renderer.compile(scene, camera);
  }

  /**
   * The foot contacts a glTF's nodes carry in their extras (ours: the feet's
   * `contacts`, frame ranges of the heel and the toe), as marks on the
   * floor where each foot stood: the steps of the last few seconds, the
   * ones standing now lit.
   */
  function markContacts() {
    const fps = info.fps || 25;
    const feet = [];
    state.character.root.traverse((o) => {
      const c = o.userData && o.userData.contacts;
      if (!c) return;
      const toe = o.children.find((child) => child.isBone);
      const side = /left|_l$|\.l$/i.test(o.name) ? 0 : 1;
      for (const [part, node] of [
        ['heel', o],
        ['toe', toe],
      ]) {
        for (const range of c[part] || []) {
          if (node && Array.isArray(range) && range.length === 2) feet.push({ node, side, range });
        }
      }
    });
    if (feet.length === 0) return;
    const mesh = new V.InstancedMesh(
      new V.CircleGeometry(state.frame.height * 0.03, 20),
      new V.MeshBasicMaterial({ transparent: true, opacity: 0.9, depthWrite: false }),
      feet.length,
    );
    const p = new V.Vector3();
    const marks = feet.map((f) => {
      const [first, last] = f.range;
      poseAt(state.start + (first + last) / 2 / fps);
      f.node.getWorldPosition(p);
      return {
        at: new V.Vector3(p.x, state.frame.floor + state.frame.height / 500, p.z),
        from: state.start + first / fps,
        to: state.start + last / fps,
        side: f.side,
        shown: null,
      };
    });
    poseAt(state.clock.time());
    mesh.renderOrder = 1;
    mesh.frustumCulled = false;
    scene.add(mesh);
    state.marks = { mesh, marks };
    paintMarks(state.clock.time());
  }

  const markColours = [
    [new V.Color(0x5a7ea8), new V.Color(0x9fd0ff)],
    [new V.Color(0xa87a5a), new V.Color(0xffc59f)],
  ];
  const flat = new V.Quaternion().setFromEuler(new V.Euler(-Math.PI / 2, 0, 0));
  const markMatrix = new V.Matrix4();
  const one = new V.Vector3(1, 1, 1);
  const none = new V.Vector3(0, 0, 0);
  /** Shows the steps of the last seconds before `t`, lighting those standing at `t`. */
  function paintMarks(t) {
    if (!state.marks) return;
    const { mesh, marks } = state.marks;
    let changed = false;
    marks.forEach((m, i) => {
      const shown = m.to < t - MARK_SECONDS || m.from > t ? 'no' : m.to >= t ? 'lit' : 'dim';
      if (shown === m.shown) return;
      m.shown = shown;
      markMatrix.compose(m.at, flat, shown === 'no' ? none : one);
      mesh.setMatrixAt(i, markMatrix);
      mesh.setColorAt(i, markColours[m.side][shown === 'lit' ? 1 : 0]);
      changed = true;
    });
    if (changed) {
      mesh.instanceMatrix.needsUpdate = true;
      mesh.instanceColor.needsUpdate = true;
    }
  }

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

  function draw() {
    if (!state.character) return;
    controls.update();
    renderer.render(scene, camera);
  }

  /** One frame: the pose at the song's time, the camera, the page. */
  function frame(now) {
    const dt = state.lastFrame ? Math.min((now - state.lastFrame) / 1000, 0.1) : 0;
    state.lastFrame = now;
    let t = state.clock.time();
    if (state.clock.playing() && t >= state.end && !info.looped) {
      state.clock.pause();
      t = state.end;
    }
    poseAt(t);
    // A jump in time (a seek) moves the camera at once; playing, smoothly.
    const jumped = Math.abs(t - state.lastTime) > 0.5;
    state.lastTime = t;
    if (state.follow && state.hips) {
      const at = followPoint(new V.Vector3());
      const k = jumped || dt === 0 ? 1 : 1 - Math.exp(-dt * 4);
      const move = at.sub(state.followAt).multiplyScalar(k);
      state.followAt.add(move);
      camera.position.add(move);
      controls.target.add(move);
    }
    paintMarks(t);
    showBeat(t);
    if (!state.scrubbing) ui.scrub.value = String(t);
    ui.clock.textContent = `${clockText(t)} / ${clockText(state.end)}`;
    ui.play.textContent = state.clock.playing() ? 'Pause' : 'Play';
    ui.play.setAttribute('aria-pressed', state.clock.playing() ? 'true' : 'false');
    draw();
    requestAnimationFrame(frame);
  }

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

  // ---- The hook -------------------------------------------------------

  hook.info = info;
  hook.seek = async (t) => {
    await state.clock.seek(t);
    // The next frame drawn shows the new time.
    await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
    return state.clock.time();
  };
  hook.time = () => ({
    song: state.clock.time(),
    animation: state.action ? state.action.time : null,
    start: state.start,
    end: state.end,
    playing: state.clock.playing(),
  });
  hook.play = () => state.clock.play();
  hook.pause = () => state.clock.pause();
  /**
   * Every bone's world position, rotation and scale, by name (three.js's
   * name: the glTF node's, made unique and without `.:/[]`), with the
   * glTF node it is.
   */
  hook.bones = () => {
    const out = {};
    state.character.root.updateMatrixWorld(true);
    const p = new V.Vector3();
    const q = new V.Quaternion();
    const s = new V.Vector3();
    for (const [name, bone] of state.bones) {
      bone.matrixWorld.decompose(p, q, s);
      const node = state.character.parser.associations.get(bone);
      out[name] = {
        position: p.toArray(),
        rotation: q.toArray(),
        scale: s.toArray(),
        node: node && node.nodes !== undefined ? node.nodes : null,
      };
    }
    return out;
  };
  /** The character's bones on the screen: their box in CSS pixels. */
  hook.screenBox = () => {
    const rect = renderer.domElement.getBoundingClientRect();
    const box = { left: Infinity, top: Infinity, right: -Infinity, bottom: -Infinity };
    const p = new V.Vector3();
    for (const bone of state.bones.values()) {
      bone.getWorldPosition(p).project(camera);
      const x = rect.left + ((p.x + 1) / 2) * rect.width;
      const y = rect.top + ((1 - p.y) / 2) * rect.height;
      box.left = Math.min(box.left, x);
      box.right = Math.max(box.right, x);
      box.top = Math.min(box.top, y);
      box.bottom = Math.max(box.bottom, y);
    }
    return { ...box, canvas: { left: rect.left, top: rect.top, width: rect.width, height: rect.height } };
  };
  /** Whether the camera follows the dancer. */
  hook.follow = (on) => setFollow(on);
  hook.clips = () => state.character.clips.map((c) => ({ name: c.name, duration: c.duration }));
  hook.selectClip = (i) => selectClip(i);
  /** The BVH text the page's download gives. */
  hook.bvh = () => {
    const download = bvhDownload(embedded('d2g-model'));
    return download ? new TextDecoder().decode(download.make()) : null;
  };

  // ---- Start ----------------------------------------------------------

  /** Milliseconds since navigation at each step of the start, for tests. */
  hook.timings = {};
  const mark = (name) => {
    hook.timings[name] = performance.now();
  };

  async function start() {
    mark('script');
    resize();
    const model = embedded('d2g-model');
    const character = await loadCharacter(model, embedded('d2g-animation'));
    mark('parsed');
    if (character.clips.length === 0) throw new Error('the file has no animation to play');
    state.character = character;
    state.bones = bonesOf(character.root);
    const hips = Number.isInteger(info.hips) ? nodeObject(character, info.hips) : null;
    state.hips = hips || rootBone(state.bones) || character.root;
    scene.add(character.root);
    // The dance first, where the file holds other animations too.
    const index = Math.max(0, character.clips.findLastIndex((c) => info.clip && c.name === info.clip));
    selectClip(index);
    // Until the song is ready, a clock that stands at the start.
    state.clock = songClock(null, state.start, state.end);
    frameCharacter();
    setFollow(true);
    makeBeatDots();
    poseAt(state.start);
    draw();
    // Drawn once the browser shows the frame: the next animation frame.
    await new Promise((resolve) => requestAnimationFrame(resolve));
    hook.firstFrameMs = performance.now();
    mark('firstFrame');
    resolveFirstFrame(hook.firstFrameMs);
    requestAnimationFrame(frame);

    // Then the floor and shadows, the song, the controls and the marks on
    // the floor.
    await finishStage();
    mark('stage');
    const song = embedded('d2g-song');
    const clock = songClock(song, state.start, state.end);
    if (clock.loaded) await clock.loaded();
    await clock.seek(state.start);
    state.clock = clock;
    mark('song');
    offerClips(character.clips, index);
    bindControls();
    offerDownloads([model, embedded('d2g-animation'), bvhDownload(model)]);
    markContacts();
    ui.play.disabled = false;
    mark('ready');
    resolveReady(performance.now());
  }

  /** A choice of animation, when the file has more than one. */
  function offerClips(clips, index) {
    if (clips.length < 2) return;
    clips.forEach((c, i) => {
      const option = document.createElement('option');
      option.value = String(i);
      option.textContent = c.name || `animation ${i + 1}`;
      ui.clip.append(option);
    });
    ui.clip.value = String(index);
    ui.clip.hidden = false;
    ui.clip.addEventListener('change', () => {
      selectClip(Number(ui.clip.value));
      state.clock.seek(state.start);
    });
  }

  const parsed = new Promise((resolve) => {
    if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', resolve, { once: true });
    else resolve();
  });
  parsed.then(start).catch((e) => {
    console.error(`dance2gltf: ${e && e.message ? e.message : e}`);
    showMessage(`This dance cannot be shown: ${e && e.message ? e.message : e}`);
    rejectFirstFrame(e);
    rejectReady(e);
  });
})();
