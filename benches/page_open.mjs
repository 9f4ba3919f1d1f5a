// Opens a dance page in headless Chromium RUNS times (each in a fresh,
// offline context of one browser) and prints the milliseconds from
// navigation to the first frame drawn (the page's own clock) and to the
// page ready to play, the fastest and the median: for benches/page.sh.
//
//   node benches/page_open.mjs PAGE.html [RUNS]
import { launch, openPage } from '../tests/browser/harness.mjs';

const [file, runs = '5'] = process.argv.slice(2);
const first = [];
const ready = [];
const browser = await launch();
try {
  for (let i = 0; i < Number(runs); i++) {
    const { page, context, log, firstFrame } = await openPage(browser, file);
    ready.push(await page.evaluate(() => window.dance2gltf.timings.ready));
    first.push(firstFrame);
    const noisy = log.console.filter((m) => m.type === 'error' || m.type === 'warning');
    if (noisy.length || log.errors.length || log.requests.length || log.failed.length) {
      throw new Error(`the page was not quiet: ${JSON.stringify(log)}`);
    }
    await context.close();
  }
} finally {
  await browser.close();
}
const sorted = (a) => [...a].sort((x, y) => x - y);
const median = (a) => sorted(a)[Math.floor((a.length - 1) / 2)];
console.log(
  `first frame: fastest ${sorted(first)[0].toFixed(0)} ms, median ${median(first).toFixed(0)} ms; ` +
    `ready to play: median ${median(ready).toFixed(0)} ms (${first.length} openings)`,
);
