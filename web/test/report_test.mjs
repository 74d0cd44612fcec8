// A session report in a real browser (Debian's Chromium, driven by
// playwright-core), opened from disk: every plot drawn on its canvas,
// nothing fetched but the file itself, no script error; a screenshot is
// saved.
//   node report_test.mjs REPORT.html PLOTS SCREENSHOT
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';

const [file, plotsWanted, screenshot] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-background-networking'],
});
let failed = null;
try {
  const page = await browser.newPage({ viewport: { width: 1150, height: 1800 } });
  const errors = [];
  const requests = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => requests.push(r.url()));
  const url = pathToFileURL(file).href;
  await page.goto(url);
  await page.waitForFunction(() => window.trimoReport !== undefined, null,
    { timeout: 20000 });
  // Each uPlot canvas: how many of its pixels something was drawn on.
  const drawn = await page.evaluate(() => Array.from(
    document.querySelectorAll('.uplot canvas')).map((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
    return n;
  }));
  const plots = await page.evaluate(() => window.trimoReport.plots);
  await page.screenshot({ path: screenshot, fullPage: true });
  const elsewhere = requests.filter((r) => r !== url);
  if (errors.length) failed = 'script errors: ' + errors.join('; ');
  else if (elsewhere.length) failed = 'fetched: ' + elsewhere.join(', ');
  else if (plots !== Number(plotsWanted) || drawn.length !== plots)
    failed = `${plots} plots, ${drawn.length} canvases, wanted ${plotsWanted}`;
  else if (drawn.some((n) => n < 2000))
    failed = 'a plot is empty: drawn pixels ' + drawn.join(', ');
  else console.log(`report: ${plots} plots drawn (${drawn.join(', ')} pixels)`);
} finally {
  await browser.close();
}
if (failed) {
  console.error(failed);
  process.exit(1);
}
