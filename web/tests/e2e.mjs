// End-to-end test of the pilot page in a real browser (Playwright's
// playwright-core driving Debian's chromium, headless, WebGL 2 by
// SwiftShader). Against $PILOT_URL (a running `afford pilot`), or, when that
// is unset, against the mock server (tests/mock-server.mjs) it starts itself:
//   open the page, run the pipeline, select a primitive with a click in the
//   3D view (the first cylinder: T1 in walkman), show its Lift field, choose
//   `remove`, drag the gizmo with the mouse and nudge it through the page's
//   hook (the same events a drag fires), undo, nudge again, execute, wait for
//   success, switch a cloud on, fetch the camera image, STOP; then open the
//   page again over a link throttled to 1 Mbit/s (CDP; it throttles the
//   WebSocket too) and time until the scene is drawn, a field after a click
//   and the proposals of remove.
// Screenshots of every widget and report.json go to $ARTEFACTS (default
// <repo>/build/web-artefacts). Exits 0 when every check passed, 1 otherwise.
//   PILOT_URL, ARTEFACTS, CHROMIUM (default /usr/bin/chromium),
//   E2E_TIMEOUT_S (pipeline and execution, default 180), PILOT_PRIMITIVE (id to click),
//   PILOT_POINT ("x,y,z": click where that world point is drawn instead),
//   PILOT_AFFORDANCE (field to show, default Lift), PILOT_OAC (default remove),
//   PILOT_EXPECT (the outcome the run must end in, default success)
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';
import { startMock } from './mock-server.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ARTEFACTS = resolve(process.env.ARTEFACTS ?? join(here, '..', '..', 'build', 'web-artefacts'));
const TIMEOUT = 1000 * Number(process.env.E2E_TIMEOUT_S ?? 180);
const AFFORDANCE = process.env.PILOT_AFFORDANCE ?? 'Lift';
const OAC = process.env.PILOT_OAC ?? 'remove';
const EXPECT = process.env.PILOT_EXPECT ?? 'success';
const ARGS = ['--headless=new', '--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'];
const VIEWPORT = { width: 1600, height: 1080 };
// 1 Mbit/s each way, 40 ms latency; the page must show the scene within
// USABLE_S there. Generous on purpose: the bundle alone (~620 KiB) needs ~5 s.
const THROTTLE = { offline: false, latency: 40, downloadThroughput: 1e6 / 8, uploadThroughput: 1e6 / 8 };
const USABLE_S = 40;
const FIELD_S = 15; // a field (≈ 9 B per contact in base64) after the click, on the same link
const WIDGETS = ['header', 'widget-a', 'widget-b', 'widget-c-panel', 'widget-d', 'widget-e', 'widget-why'];

const results = [];
function check(name, ok, detail = '') {
  results.push({ name, ok: Boolean(ok), detail });
  console.log(`${ok ? 'ok' : 'FAIL'} - ${name}${detail ? `: ${detail}` : ''}`);
  return Boolean(ok);
}
const tid = (id) => `[data-testid="${id}"]`;

/** Distinct colours (4 bits per channel) and the share of pixels unlike the
 *  most common one (the background). */
function canvasStats(file) {
  const png = PNG.sync.read(readFileSync(file));
  const counts = new Map();
  for (let i = 0; i < png.data.length; i += 4) {
    const c = ((png.data[i] >> 4) << 8) | ((png.data[i + 1] >> 4) << 4) | (png.data[i + 2] >> 4);
    counts.set(c, (counts.get(c) ?? 0) + 1);
  }
  const background = Math.max(...counts.values());
  return { colours: counts.size, foreground: 1 - background / (png.width * png.height) };
}

async function shoot(page, name) {
  const file = join(ARTEFACTS, `${name}.png`);
  await page.locator(tid(name)).screenshot({ path: file });
  return file;
}

/** Statuses shown by widget E from now on, recorded in the page. */
async function recordStatuses(page) {
  await page.evaluate((sel) => {
    const el = document.querySelector(sel);
    window.__statuses = [el.textContent];
    new MutationObserver(() => window.__statuses.push(el.textContent)).observe(el, { childList: true, characterData: true, subtree: true });
  }, tid('exec-status'));
}

async function mainRun(browser, url) {
  const page = await browser.newPage({ viewport: VIEWPORT });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.afford?.state.welcome !== null, null, { timeout: 30000 });
  check('welcome received, role shown', /pilot|viewer/.test(await page.locator(tid('role')).innerText()),
    await page.locator(tid('role')).innerText());

  // A: run the pipeline once.
  const sceneBefore = await page.evaluate(() => window.afford.state.scene?.scene ?? 0);
  await page.click(tid('pipeline-run'));
  await page.waitForFunction((s) => (window.afford.state.scene?.scene ?? 0) !== s, sceneBefore, { timeout: TIMEOUT });
  const scene = await page.evaluate(() => window.afford.state.scene);
  const listed = await page.locator('li.prim').count();
  check('D lists every primitive of the scene', listed === scene.primitives.length && listed > 0, `${listed} listed`);
  check('A shows the stages with times', (await page.locator(`${tid('pipeline-stages')} tr`).count()) === scene.stages.length,
    `${scene.stages.length} stages`);

  // C: click the primitive in the 3D view: where PILOT_POINT is in the world
  // (whatever perception made of the object there), else PILOT_PRIMITIVE's
  // centre, else the first cylinder's (T1).
  const point = process.env.PILOT_POINT ? process.env.PILOT_POINT.split(',').map(Number) : null;
  let want = Number(process.env.PILOT_PRIMITIVE ?? (scene.primitives.find((p) => p.type === 'cylinder') ?? scene.primitives[0]).id);
  const at = point ? await page.evaluate((q) => window.afford.screenOfPoint(...q), point)
    : await page.evaluate((id) => window.afford.screenOf(id), want);
  await page.mouse.click(at.x, at.y);
  // (primitive 0 is "nothing selected")
  await page.waitForFunction(() => (window.afford.state.selection?.primitive ?? 0) > 0, null, { timeout: 10000 }).catch(() => {});
  let picked = await page.evaluate(() => window.afford.state.selection?.primitive ?? 0);
  if (point && picked > 0) want = picked;
  check('a click in the 3D view selects a primitive', picked > 0, `clicked #${want} at (${at.x.toFixed(0)}, ${at.y.toFixed(0)}), selected #${picked}`);
  if (picked !== want) {
    await page.click(tid(`primitive-${want}-head`));
    await page.waitForFunction((id) => window.afford.state.selection?.primitive === id, want, { timeout: 10000 });
    picked = want;
  }
  check('D marks the selection', await page.locator(`${tid(`primitive-${want}`)}.on`).count() === 1);

  // D: the affordance's field (Lift), then the OAC (remove) and its proposals.
  const lift = tid(`affordance-${want}-${AFFORDANCE}`);
  let fieldS = null;
  if (check(`the selected primitive affords ${AFFORDANCE}`, await page.locator(lift).count() === 1)) {
    const t = Date.now();
    await page.click(lift);
    await page.waitForFunction(() => window.afford.fieldPoints() > 0, null, { timeout: 20000 }).catch(() => {});
    fieldS = (Date.now() - t) / 1000;
    check(`the ${AFFORDANCE} field is drawn as points`, await page.evaluate(() => window.afford.fieldPoints()) > 0,
      `${await page.evaluate(() => window.afford.fieldPoints())} contacts, ${fieldS.toFixed(1)} s after the click`);
  }
  await page.click(tid(`oac-${OAC}`), { timeout: 10000 });
  await page.waitForFunction((o) => window.afford.state.selection?.oac === o && window.afford.state.selection.poses.length > 0,
    OAC, { timeout: TIMEOUT });
  // The proposals message may come after the selection: wait for its rows.
  await page.waitForSelector(`${tid('proposal-list')} tr`, { timeout: 30000 }).catch(() => {});
  const proposals = await page.locator(`${tid('proposal-list')} tr`).count();
  check(`D ranks the proposals of ${OAC}`, proposals > 0, `${proposals} proposals`);
  await page.waitForSelector(`${tid('why-chain')} tr`, { timeout: 20000 }).catch(() => {});
  check('Why this pose lists the chain', await page.locator(`${tid('why-chain')} tr`).count() > 1,
    `${await page.locator(`${tid('why-chain')} tr`).count()} nodes`);

  // E: a real mouse drag on the gizmo's x handle, then the hook's nudge.
  const undo0 = await page.evaluate(() => window.afford.state.selection.undo);
  const g = await page.evaluate(() => window.afford.gizmoScreen());
  const dx = g.xAxis.x - g.center.x, dy = g.xAxis.y - g.center.y, len = Math.hypot(dx, dy) || 1;
  const from = { x: g.center.x + (30 * dx) / len, y: g.center.y + (30 * dy) / len };
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  for (let i = 1; i <= 10; i++) await page.mouse.move(from.x + (1.5 * i * dx) / len, from.y + (1.5 * i * dy) / len);
  await page.mouse.up();
  await page.waitForFunction((u) => window.afford.state.selection.undo > u, undo0, { timeout: 5000 }).catch(() => {});
  const dragged = await page.evaluate((u) => window.afford.state.selection.undo > u, undo0);
  results.push({ name: 'mouse drag on the gizmo (informative)', ok: true, detail: dragged ? 'moved the hand' : 'missed the handle' });
  console.log(`info - a mouse drag on the gizmo's x handle ${dragged ? 'moved the hand (undone)' : 'did not catch the handle'}`);
  if (dragged) {
    await page.click(tid('undo'));
    await page.waitForFunction((u) => window.afford.state.selection.undo === u, undo0, { timeout: 20000 }).catch(() => {});
  }
  // Nudges go along the primitive's axis (a pipe: along it, so the grasp still holds), else up.
  const prim = scene.primitives.find((p) => p.id === want);
  const axis = prim.shape?.axis ?? [0, 0, 1], norm = Math.hypot(...axis);
  const along = (m) => axis.map((x) => (m * x) / norm);

  const undo1 = await page.evaluate(() => window.afford.state.selection.undo);
  const sent = await page.evaluate(() => window.afford.client.bytesOut);
  await page.evaluate((d) => window.afford.nudge(...d), along(0.02));
  await page.waitForFunction((u) => window.afford.state.selection.undo > u, undo1, { timeout: 20000 }).catch(() => {});
  check('a nudge sends the pose (undo depth grows)', await page.evaluate((u) => window.afford.state.selection.undo > u, undo1));
  check('b, d, u, E shown live', /\d\.\d+/.test(await page.locator(tid('belief-readout')).innerText()),
    (await page.locator(`${tid('belief-readout')} tbody`).innerText()).replace(/\s+/g, ' '));
  check('evaluate messages went out while nudging', await page.evaluate((b) => window.afford.client.bytesOut > b, sent));
  const undo2 = await page.evaluate(() => window.afford.state.selection.undo);
  await page.click(tid('undo'));
  await page.waitForFunction((u) => window.afford.state.selection.undo < u, undo2, { timeout: 20000 }).catch(() => {});
  check('undo reverts one adjustment', await page.evaluate((u) => window.afford.state.selection.undo === u - 1, undo2));
  await page.evaluate((d) => window.afford.nudge(...d), along(0.01));

  // B: a stage cloud on request, and the camera image.
  await page.check(tid('cloud-toggle-segmented'));
  await page.waitForFunction(() => window.afford.cloudStages().includes('segmented'), null, { timeout: 30000 }).catch(() => {});
  check('B: the segmented cloud is drawn on request', await page.evaluate(() => window.afford.cloudStages().includes('segmented')),
    await page.locator(tid('cloud-count-segmented')).innerText());
  await page.click(tid('camera-update'));
  await page.waitForFunction((s) => document.querySelector(s)?.naturalWidth > 0, tid('camera-image'), { timeout: 30000 }).catch(() => {});
  check('B: the camera image is shown', await page.evaluate((s) => document.querySelector(s).naturalWidth > 0, tid('camera-image')));

  // E: execute and wait for the outcome.
  await recordStatuses(page);
  await page.click(tid('execute'));
  await page.waitForFunction((s) => /success|failed|stopped|refuted|inconclusive|confirmed/.test(document.querySelector(s).textContent),
    tid('exec-status'), { timeout: TIMEOUT }).catch(() => {});
  const statuses = await page.evaluate(() => window.__statuses);
  check('E: execution shows in progress', statuses.some((s) => s.startsWith('in progress')), `${statuses.length} status changes`);
  check(`E: execution ends in ${EXPECT}`, (await page.locator(tid('exec-status')).innerText()) === EXPECT,
    `${await page.locator(tid('exec-status')).innerText()}; ${await page.locator(tid('exec-outcome')).innerText()}`);

  await page.waitForTimeout(300);
  mkdirSync(ARTEFACTS, { recursive: true });
  for (const w of WIDGETS) await shoot(page, w);
  await page.screenshot({ path: join(ARTEFACTS, 'page.png') });
  const canvas = canvasStats(await shoot(page, 'view-canvas'));
  check('C: the 3D canvas is not blank', canvas.colours >= 12 && canvas.foreground > 0.05,
    `${canvas.colours} distinct colours, ${(100 * canvas.foreground).toFixed(0)}% foreground`);
  const logLines = await page.locator(`${tid('event-log')} li`).allInnerTexts();
  check('E: the event log has the run', logLines.length >= 5 && logLines.some((l) => l.includes(`outcome of ${OAC}`)),
    `${logLines.length} lines`);

  // STOP: always accepted; on the mock also during a run.
  if (!process.env.PILOT_URL) {
    await recordStatuses(page);
    await page.click(tid('execute'));
    await page.waitForFunction(() => window.__statuses.some((s) => s.startsWith('in progress')), null, { timeout: 10000 }).catch(() => {});
  }
  await page.click(tid('stop'));
  await page.waitForFunction((s) => document.querySelector(s).textContent === 'stopped', tid('exec-status'), { timeout: 10000 }).catch(() => {});
  check('STOP is acknowledged (stopped)', (await page.locator(tid('exec-status')).innerText()) === 'stopped');
  // A: continuous perception — scenes keep coming while the box is ticked.
  const before = await page.evaluate(() => window.afford.state.scene?.scene ?? 0);
  await page.check(tid('pipeline-continuous'));
  await page.click(tid('pipeline-run'));
  await page.waitForFunction((s) => (window.afford.state.scene?.scene ?? 0) >= s + 2, before, { timeout: TIMEOUT }).catch(() => {});
  await page.uncheck(tid('pipeline-continuous'));
  const during = await page.evaluate(() => window.afford.state.scene?.scene ?? 0);
  await page.waitForTimeout(process.env.PILOT_URL ? 8000 : 500);  // the request in flight comes back, and no other
  const after = await page.evaluate(() => window.afford.state.scene?.scene ?? 0);
  check('A: continuous keeps perceiving until unticked', during >= before + 2 && after <= during + 1,
    `scenes ${before} -> ${during} (ticked) -> ${after} (unticked)`);
  // E: the robot's base, set from the page (the `base` command; `state` follows).
  await page.fill(tid('base-x'), '0.3');
  await page.fill(tid('base-y'), '-0.2');
  await page.fill(tid('base-yaw'), '10');
  await page.click(tid('base-set'));
  await page.waitForFunction(() => Math.abs((window.afford.state.base?.position[0] ?? 0) - 0.3) < 1e-6, null, { timeout: 20000 }).catch(() => {});
  const base = await page.evaluate(() => window.afford.state.base);
  check('E: Set base moves the robot', Math.abs(base.position[0] - 0.3) < 1e-6 && Math.abs(base.position[1] + 0.2) < 1e-6 &&
    Math.abs(2 * Math.atan2(base.rotation[3], base.rotation[0]) - (10 * Math.PI) / 180) < 1e-6, JSON.stringify(base.position));
  // A second page asking to view: a viewer while this one is in control.
  const viewer = await browser.newPage({ viewport: VIEWPORT });
  await viewer.goto(`${url}${url.includes('?') ? '&' : '?'}role=viewer`);
  await viewer.waitForFunction(() => window.afford?.state.welcome !== null, null, { timeout: 30000 }).catch(() => {});
  const role = await viewer.locator(tid('role')).innerText();
  check('a second page is a viewer', /^viewer/.test(role), role);
  const disabled = await viewer.evaluate(() => ['execute', 'undo', 'pipeline-run']
    .map((id) => document.querySelector(`[data-testid="${id}"]`)?.disabled === true));
  check('a viewer\'s pilot-only buttons are disabled, STOP is not',
    disabled.every(Boolean) && !(await viewer.locator(tid('stop')).isDisabled()), JSON.stringify(disabled));
  await viewer.close();
  check('no page errors', errors.length === 0, errors.join('; '));
  const bytes = await page.evaluate(() => ({ in: window.afford.client.bytesIn, out: window.afford.client.bytesOut }));
  await page.close();
  return { scene: scene.scene, primitives: scene.primitives.length, field_s: fieldS, proposals, canvas, dragged, statuses, bytes };
}

/** The page over 1 Mbit/s: time until the latest scene is drawn, and the bytes received. */
async function throttledRun(browser, url) {
  const context = await browser.newContext({ viewport: VIEWPORT });
  const page = await context.newPage();
  const cdp = await context.newCDPSession(page);
  await cdp.send('Network.enable');
  await cdp.send('Network.emulateNetworkConditions', THROTTLE);
  const bytes = { http: 0, ws: 0, frames: 0 };
  cdp.on('Network.loadingFinished', (e) => { bytes.http += e.encodedDataLength; });
  cdp.on('Network.webSocketFrameReceived', (e) => { bytes.ws += Buffer.byteLength(e.response.payloadData); bytes.frames++; });
  const t0 = Date.now();
  await page.goto(url, { timeout: 1000 * USABLE_S });
  const tLoaded = (Date.now() - t0) / 1000;
  await page.waitForFunction(() => (window.afford?.state.scene?.primitives.length ?? 0) > 0 &&
    document.querySelectorAll('li.prim').length > 0, null, { timeout: 1000 * USABLE_S }).catch(() => {});
  const usable = (Date.now() - t0) / 1000;
  const drawn = await page.evaluate(() => (window.afford?.state.scene?.primitives.length ?? 0) > 0);
  check(`1 Mbit/s: the scene is received and drawn within ${USABLE_S} s`, drawn && usable < USABLE_S,
    `page loaded in ${tLoaded.toFixed(1)} s, scene drawn at ${usable.toFixed(1)} s; ${bytes.http} B over HTTP, ${bytes.ws} B in ${bytes.frames} WebSocket frames`);
  // Interaction over the same link: select, show a field, choose an OAC.
  const interact = {};
  const first = await page.evaluate((want) => {
    const ps = window.afford?.state.scene?.primitives ?? [];
    const p = ps.find((x) => x.affordances.some((a) => a.node === want)) ?? ps.find((x) => x.affordances.length > 0);
    return p ? { id: p.id, node: p.affordances.some((a) => a.node === want) ? want : p.affordances[0].node } : null;
  }, AFFORDANCE);
  if (first) {
    const ws0 = bytes.ws;
    let t = Date.now();
    await page.click(tid(`affordance-${first.id}-${first.node}`));
    await page.waitForFunction(() => window.afford.fieldPoints() > 0, null, { timeout: 1000 * FIELD_S }).catch(() => {});
    interact.field_s = (Date.now() - t) / 1000;
    interact.field_bytes = bytes.ws - ws0;
    check(`1 Mbit/s: selecting an affordance draws its field within ${FIELD_S} s`,
      await page.evaluate(() => window.afford.fieldPoints() > 0),
      `${first.node} on #${first.id}: ${interact.field_s.toFixed(1)} s, ${interact.field_bytes} B over the WebSocket`);
    if (await page.locator(tid(`oac-${OAC}`)).count()) {
      t = Date.now();
      await page.click(tid(`oac-${OAC}`));
      await page.waitForSelector(`${tid('proposal-list')} tr`, { timeout: 1000 * FIELD_S }).catch(() => {});
      interact.proposals_s = (Date.now() - t) / 1000;
      console.log(`info - 1 Mbit/s: ${OAC}'s proposals listed after ${interact.proposals_s.toFixed(1)} s`);
    }
  }
  const file = join(ARTEFACTS, 'throttled-view-canvas.png');
  await page.locator(tid('view-canvas')).screenshot({ path: file });
  const canvas = canvasStats(file);
  check('1 Mbit/s: the 3D canvas is not blank', canvas.colours >= 12, `${canvas.colours} distinct colours`);
  await context.close();
  return { throttle: THROTTLE, loaded_s: tLoaded, usable_s: usable, bytes, interact };
}

async function main() {
  let mock = null;
  let url = process.env.PILOT_URL;
  if (!url) { mock = await startMock({ port: 0, quiet: true }); url = mock.url; }
  console.log(`e2e: ${url}${mock ? ' (mock server)' : ''}; artefacts ${ARTEFACTS}`);
  mkdirSync(ARTEFACTS, { recursive: true });
  const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', args: ARGS });
  const report = { url, mock: Boolean(mock), started: new Date().toISOString() };
  try {
    report.main = await mainRun(browser, url);
    report.throttled = await throttledRun(browser, url);
  } catch (e) {
    check('the run completed', false, String(e.message ?? e).split('\n')[0]);
  } finally {
    await browser.close();
    if (mock) await mock.close();
  }
  report.checks = results;
  writeFileSync(join(ARTEFACTS, 'report.json'), `${JSON.stringify(report, null, 2)}\n`);
  const failed = results.filter((r) => !r.ok).length;
  console.log(`e2e: ${results.length - failed}/${results.length} checks passed`);
  process.exit(failed ? 1 : 0);
}

await main();
