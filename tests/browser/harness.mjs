// Drives a dance page in headless Chromium through playwright-core and
// reads back from the page itself: what it logged and requested, when it
// drew its first frame, its bones' world transforms at a song time, its
// clocks after real playing, screenshots and its downloads.
//
// Generic: any page the HTML writer makes exposes the same
// `window.dance2gltf` hook.
//
//   DANCE2GLTF_CHROMIUM        the browser (tests/setup/chromium.sh)
//   DANCE2GLTF_PLAYWRIGHT_DIR  the folder holding node_modules/playwright-core
import { createRequire } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

/** playwright-core's chromium, from the tools folder. */
function playwright() {
  const dir = process.env.DANCE2GLTF_PLAYWRIGHT_DIR;
  if (!dir) throw new Error('DANCE2GLTF_PLAYWRIGHT_DIR is not set (run tests/setup/chromium.sh)');
  const require = createRequire(path.join(dir, 'node_modules', 'index.js'));
  return require('playwright-core').chromium;
}

/**
 * Starts headless Chromium. The flags keep it off this closed network
 * (no background requests, no component updates) and let it play audio
 * without a user's click into a fake output device.
 */
export async function launch() {
  const executablePath = process.env.DANCE2GLTF_CHROMIUM || '/usr/bin/chromium';
  return playwright().launch({
    executablePath,
    headless: true,
    args: [
      '--no-sandbox',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--disable-quic',
      '--no-first-run',
      '--autoplay-policy=no-user-gesture-required',
    ],
  });
}

/**
 * Opens a page file in a fresh, offline context and waits for its first
 * frame. Returns { page, context, log, firstFrame } where `log` gathers
 * console messages, page errors, requests that are not the page itself,
 * failed requests and dialogs (an `alert` from injected markup would be
 * one), and `firstFrame` is the milliseconds from navigation to the first
 * frame shown, by the page's own clock; it returns once the page is ready
 * to play.
 */
export async function openPage(browser, file, { width = 960, height = 600, timeout = 30000 } = {}) {
  const context = await browser.newContext({
    viewport: { width, height },
    offline: true,
    acceptDownloads: true,
  });
  const page = await context.newPage();
  const url = pathToFileURL(path.resolve(file)).href;
  const log = { console: [], errors: [], requests: [], failed: [], dialogs: [] };
  page.on('console', (m) => log.console.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => log.errors.push(String(e)));
  page.on('request', (r) => {
    if (r.url() !== url && !r.url().startsWith('blob:') && !r.url().startsWith('data:')) {
      log.requests.push(r.url());
    }
  });
  page.on('requestfailed', (r) => log.failed.push(`${r.url()}: ${r.failure() && r.failure().errorText}`));
  page.on('dialog', (d) => {
    log.dialogs.push(`${d.type()}: ${d.message()}`);
    d.dismiss().catch(() => {});
  });
  await page.goto(url, { waitUntil: 'load', timeout });
  const firstFrame = await page.evaluate(
    () =>
      new Promise((resolve, reject) => {
        const fail = (e) => reject(new Error(String(e && e.message ? e.message : e)));
        const wait = () => {
          const hook = window.dance2gltf;
          if (!hook || !hook.ready) return setTimeout(wait, 10);
          // The first frame's time, once the song and controls are ready too.
          hook.firstFrame.then((ms) => hook.ready.then(() => resolve(ms), fail), fail);
        };
        wait();
      }),
  );
  return { page, context, log, firstFrame };
}

/** The bones' world transforms at song time `t`: { time, bones }. */
export async function bonesAt(page, t) {
  return page.evaluate(async (t) => {
    const time = await window.dance2gltf.seek(t);
    return { time, bones: window.dance2gltf.bones(), clock: window.dance2gltf.time() };
  }, t);
}

/**
 * Plays from song time `from` for `seconds` of real time, then reads the
 * song's and the animation's clocks at one instant, with the wall time
 * that passed.
 */
export async function playFor(page, from, seconds) {
  return page.evaluate(
    async ({ from, seconds }) => {
      const hook = window.dance2gltf;
      await hook.seek(from);
      const wallStart = performance.now();
      await hook.play();
      await new Promise((r) => setTimeout(r, seconds * 1000));
      // The next frame drawn, then both clocks at once.
      await new Promise((r) => requestAnimationFrame(() => r()));
      const clock = hook.time();
      const wall = (performance.now() - wallStart) / 1000;
      hook.pause();
      return { ...clock, wall, fromTime: from };
    },
    { from, seconds },
  );
}

/**
 * Plays from the start for `seconds` of real time, reading both clocks at
 * every frame drawn, and the bones at the first frame after each time the
 * animation wrapped round (a loop's page plays round and round): returns
 * { frames: [{ song, animation }], wraps: [{ song, animation, bones }] }.
 */
export async function playRounds(page, seconds) {
  return page.evaluate(async (seconds) => {
    const hook = window.dance2gltf;
    await hook.seek(hook.time().start);
    const frames = [];
    const wraps = [];
    await hook.play();
    const until = performance.now() + seconds * 1000;
    let last = null;
    while (performance.now() < until) {
      await new Promise((r) => requestAnimationFrame(() => r()));
      const { song, animation } = hook.time();
      frames.push({ song, animation });
      if (last !== null && animation < last) wraps.push({ song, animation, bones: hook.bones() });
      last = animation;
    }
    hook.pause();
    return { frames, wraps };
  }, seconds);
}

/** A PNG of the page at song time `t`, written to `file`. */
export async function screenshot(page, t, file) {
  await page.evaluate((t) => window.dance2gltf.seek(t), t);
  await page.screenshot({ path: file });
}

/** Clicks the download link for `extension` and saves what it gives. */
export async function download(page, extension, file) {
  const link = page.locator('#downloads a', { hasText: extension });
  const [got] = await Promise.all([page.waitForEvent('download'), link.click()]);
  await got.saveAs(file);
  return got.suggestedFilename();
}

/**
 * The controls as a user works them, from song time `from`: a click on
 * Play, Space (the button still focused) to pause, Space to play again and
 * to pause, then the time bar dragged to song time `to`. Returns whether the song played after each
 * step, and the clocks and the shown time after the drag.
 */
export async function useControls(page, { from, to }) {
  const playing = () => page.evaluate(() => window.dance2gltf.time().playing);
  const settle = () => page.waitForTimeout(300);
  await page.evaluate((t) => window.dance2gltf.seek(t), from);
  await page.locator('#play').click();
  await settle();
  const clicked = await playing();
  await page.keyboard.press('Space');
  await settle();
  const spaced = await playing();
  await page.keyboard.press('Space');
  await settle();
  const spacedAgain = await playing();
  await page.keyboard.press('Space');
  await settle();
  await page.locator('#scrub').fill(String(to));
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const scrubbed = await page.evaluate(() => window.dance2gltf.time());
  const shown = await page.locator('#clock').textContent();
  return { clicked, spaced, spacedAgain, paused: !(await playing()), scrubbed, shown };
}
