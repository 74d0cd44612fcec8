// The live viewer in a real browser (Debian's Chromium, driven by
// playwright-core): the page connects to the server's WebSocket, lists the
// sensors the server has, and draws a skeleton whose joints are where the
// server said; a screenshot is saved.
//   node viewer_test.mjs URL SENSORS SCREENSHOT
import { chromium } from 'playwright-core';

const [url, sensorsWanted, screenshot] = process.argv.slice(2);
// /state.json with the page's own query (its token).
const stateUrl = new URL('/state.json', url);
stateUrl.search = new URL(url).search;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
let failed = null;
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  // Connected, every sensor listed, a person drawn with most joints
  // fused (a loaded machine's first frames may fuse fewer).
  await page.waitForFunction((n) => {
    const s = window.trimoState;
    return document.getElementById('status').textContent === 'live' && s &&
      s.sensors.length === n && s.people.length > 0 &&
      s.people[0].joints.filter((j) => j).length >= 20 &&
      document.querySelectorAll('#sensors tbody tr').length === n;
  }, Number(sensorsWanted), { timeout: 20000 });
  // The spheres drawn for the first person against the message's joints.
  const check = await page.evaluate(() => {
    const s = window.trimoState;
    const drawn = window.trimoViewer.jointPositions(s.people[0].id);
    let worst = 0, compared = 0;
    s.people[0].joints.forEach((j, i) => {
      if (!j) return;
      const d = Math.hypot(drawn[i][0] - j[0], drawn[i][1] - j[1], drawn[i][2] - j[2]);
      worst = Math.max(worst, d);
      compared++;
    });
    return { worst, compared, sensors: s.sensors.length };
  });
  if (check.compared < 20 || check.worst > 1e-6) {
    throw new Error(`drawn joints differ from the server's: ${JSON.stringify(check)}`);
  }
  // Each sensor's own skeleton, when asked for.
  await page.check('#raw');
  await page.waitForFunction(() => (window.trimoState.raw || []).length > 0,
    null, { timeout: 5000 });
  // The joint angles: the person's knee in the message (once the server
  // has scaled their body), and on the plot when chosen.
  await page.selectOption('#joint', 'a:knee_angle_r');
  await page.waitForFunction(() => {
    const p = window.trimoState.people[0];
    return p && p.angles && Number.isFinite(p.angles.knee_angle_r) &&
      window.trimoViewer.plotPoints() > 5;
  }, null, { timeout: 15000 });
  const knee = await page.evaluate(() => window.trimoState.people[0].angles.knee_angle_r);
  if (!(knee > -15 && knee < 150)) throw new Error(`knee angle ${knee}`);
  // And the message itself is what the server serves.
  const server = await (await fetch(stateUrl)).json();
  if (server.sensors.length !== Number(sensorsWanted)) {
    throw new Error(`server has ${server.sensors.length} sensors`);
  }
  if (errors.length) throw new Error('page errors: ' + errors.join('; '));
  await page.screenshot({ path: screenshot });
  console.log(`viewer test passed: ${check.sensors} sensors, ${check.compared} joints drawn where the server put them, knee ${knee.toFixed(1)} deg plotted; ${screenshot}`);
} catch (e) {
  failed = e;
} finally {
  await browser.close();
}
if (failed) {
  console.error(String(failed));
  process.exit(1);
}
