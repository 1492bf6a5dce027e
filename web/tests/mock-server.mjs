// The front end's test double: a small HTTP + WebSocket server speaking
// afford.pilot/1 (docs/PILOT.md) with canned but protocol-correct messages —
// a walkman-like scene (a horizontal pipe first, then supports, a wall, a
// ball and a block), a belief field per affordance, proposals, an execute
// that sends progress per phase then an outcome, stop, undo, clouds, an
// image, explanations and stats. It serves the built page from its root.
//
//   node tests/mock-server.mjs [--root DIR] [--port N]   (root: $AFFORD_WEB_DIR or <repo>/build/web; port 8080, 0 = any)
//
// It is no model of afford: numbers are made up, only the shapes of the
// messages and their order follow the protocol. Imported by tests/e2e.mjs.
import { createServer } from 'node:http';
import { readFileSync, readdirSync, existsSync } from 'node:fs';
import { dirname, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { PNG } from 'pngjs';
import { WebSocketServer } from 'ws';

const here = dirname(fileURLToPath(import.meta.url));
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.png': 'image/png' };
const STAGES = ['captured', 'transformed', 'filtered', 'segmented', 'labelled'];  // cloud stages
// The pipeline's timed stages, as the real server names them (PILOT.md).
const PIPELINE = ['capture and registration', 'filter', 'segmentation', 'primitives', 'affordances'];
const iso = (t = Date.now()) => new Date(t).toISOString();
const DOWN = [0, 1, 0, 0]; // (w, x, y, z): 180° about x, the grasp direction z pointing down

/** The OAC library of the repository (data/oacs), as welcome lists it. */
function loadOacs() {
  const dir = join(here, '..', '..', 'data', 'oacs');
  if (!existsSync(dir)) return [{ name: 'remove', kind: 'execution', affordance: 'Lift', parameters: [] }];
  return readdirSync(dir).filter((f) => f.endsWith('.json')).sort().map((f) => {
    const o = JSON.parse(readFileSync(join(dir, f), 'utf8'));
    return { name: o.name, kind: o.kind, affordance: o.affordance,
      parameters: (o.parameters ?? []).map(({ name, value, min, max, unit, description }) =>
        ({ name, value, min, max, unit, description })) };
  });
}

const aff = (node, max_e, above_half) => ({ node, max_e, above_half });
const box = (center, half, axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]) => ({ center, axes, half });
function scenePrimitives() {
  return [
    { id: 1, type: 'cylinder', name: 'T1 pipe', box: box([1.6, 0, 0.98], [0.03, 0.4, 0.03], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
      shape: { point: [1.6, 0, 0.98], axis: [0, 1, 0], radius: 0.03, length: 0.8 },
      affordances: [aff('Lift', 0.82, 412), aff('Grasp', 0.86, 530), aff('Push', 0.64, 210), aff('Pull', 0.61, 198)] },
    { id: 2, type: 'box', name: 'support', box: box([1.6, -0.3, 0.47], [0.05, 0.05, 0.47]),
      affordances: [aff('Lean', 0.55, 20), aff('Hold', 0.52, 12)] },
    { id: 3, type: 'box', name: 'support', box: box([1.6, 0.3, 0.47], [0.05, 0.05, 0.47]),
      affordances: [aff('Lean', 0.55, 18), aff('Hold', 0.51, 9)] },
    { id: 4, type: 'plane', name: 'wall', box: box([2.6, 0, 1.2], [0.01, 1.2, 1.2], [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]),
      shape: { normal: [-1, 0, 0], thickness: 0.05,
        polygon: [[2.6, -1.2, 0], [2.6, 1.2, 0], [2.6, 1.2, 2.4], [2.6, -1.2, 2.4]] },
      affordances: [aff('Lean', 0.91, 1800), aff('Support', 0.12, 0)] },
    { id: 5, type: 'sphere', name: 'ball', box: box([1.25, 0.7, 0.9], [0.1, 0.1, 0.1]),
      shape: { center: [1.25, 0.7, 0.9], radius: 0.1 }, affordances: [aff('Grasp', 0.7, 90), aff('Lift', 0.66, 60)] },
    { id: 6, type: 'plane', name: 'floor', box: box([1.5, 0, 0], [1.5, 1.5, 0.005]),
      shape: { normal: [0, 0, 1], thickness: 0.01, polygon: [[0, -1.5, 0], [3, -1.5, 0], [3, 1.5, 0], [0, 1.5, 0]] },
      affordances: [aff('Support', 0.95, 4000)] },
  ];
}

/** Contacts on a primitive (a grid on its box) with an E per contact. */
function contacts(p, node) {
  const out = [];
  if (p.type === 'cylinder') {
    const { point, radius, length } = p.shape;
    for (let i = 0; i < 40; i++) for (let k = 0; k < 16; k++) {
      const a = (2 * Math.PI * k) / 16, y = point[1] - length / 2 + (length * (i + 0.5)) / 40;
      const top = Math.sin(a); // 1 on top of the pipe, −1 below
      out.push([[point[0] + radius * Math.cos(a), y, point[2] + radius * top],
        Math.max(0, Math.min(1, 0.5 + 0.45 * top - (node === 'Push' ? 0.2 : 0)))]);
    }
  } else {
    const { center: c, half: hh } = p.box;
    for (let i = 0; i < 12; i++) for (let k = 0; k < 12; k++) {
      const u = (i + 0.5) / 12 * 2 - 1, v = (k + 0.5) / 12 * 2 - 1;
      out.push([[c[0] + hh[0] * u, c[1] + hh[1] * v, c[2] + hh[2]], Math.max(0, Math.min(1, 0.5 + 0.4 * (1 - Math.hypot(u, v))))]);
    }
  }
  return out;
}

function quantise(points, signed) {
  const origin = [0, 1, 2].map((k) => Math.min(...points.map((p) => p[k])));
  const scale = 0.001;
  const buf = Buffer.alloc(points.length * 6);
  points.forEach((p, i) => p.forEach((x, k) => {
    const q = Math.round((x - origin[k]) / scale);
    if (signed) buf.writeInt16LE(Math.min(32767, q), 6 * i + 2 * k); else buf.writeUInt16LE(Math.min(65535, q), 6 * i + 2 * k);
  }));
  return { origin, scale, data: buf.toString('base64') };
}

function fieldMessage(p, node) {
  const c = contacts(p, node);
  const q = quantise(c.map((x) => x[0]), false);
  return { type: 'field', primitive: p.id, affordance: node, contacts: c.length, origin: q.origin, scale: q.scale,
    positions: q.data, values: Buffer.from(c.map((x) => Math.round(255 * x[1]))).toString('base64') };
}

function cloudMessage(stage, primitives) {
  const pts = [], labels = [];
  for (const p of primitives) for (const [x] of contacts(p, 'Grasp')) { pts.push(x); labels.push(p.id); }
  if (stage === 'captured' || stage === 'transformed') for (let i = 0; i < 400; i++) { pts.push([Math.random() * 3, Math.random() * 3 - 1.5, 0]); labels.push(-1); }
  const q = quantise(pts, true);
  const m = { type: 'cloud', stage, count: pts.length, origin: q.origin, scale: q.scale, points: q.data };
  if (stage === 'segmented' || stage === 'labelled') {
    const b = Buffer.alloc(labels.length * 2);
    labels.forEach((l, i) => b.writeInt16LE(l, 2 * i));
    m.labels = b.toString('base64');
  }
  return m;
}

function imageMessage() {
  const png = new PNG({ width: 160, height: 120 });
  for (let y = 0; y < 120; y++) for (let x = 0; x < 160; x++) {
    const pipe = Math.abs(y - 52) < 4, support = Math.abs(x - 55) < 5 || Math.abs(x - 105) < 5;
    const depth = pipe ? 0.2 : support && y > 52 ? 0.3 : 0.45 + 0.5 * (y / 120);
    const i = 4 * (160 * y + x);
    png.data[i] = 255 * (1 - depth); png.data[i + 1] = 120 + 100 * Math.sin(3 * depth); png.data[i + 2] = 255 * depth; png.data[i + 3] = 255;
  }
  return { type: 'image', width: 160, height: 120, png: PNG.sync.write(png).toString('base64') };
}

function proposalsFor(p, oac) {
  const c = p.shape?.point ?? p.box.center, top = c[2] + (p.shape?.radius ?? p.box.half[2]);
  const list = [0, 1, 2, 3, 4].map((i) => {
    const e = 0.82 - 0.04 * i, u = 0.2 + 0.02 * i, b = e - u / 2;
    return { rank: i, poses: [{ position: [c[0], c[1] + [0, -0.1, 0.1, -0.2, 0.2][i], top], rotation: DOWN }],
      b, d: 1 - b - u, u, e };
  });
  return { type: 'proposals', primitive: p.id, oac, list,
    filters: [{ name: 'reach', removed: 12, example: 'beyond max_reach' }, { name: 'approach', removed: 3, example: 'palm blocked' }] };
}

function explanation(node, distance) {
  const m = Math.max(0, 1 - distance / 0.08);
  const row = (n, depth, rule, b, d) => ({ node: n, depth, rule, b, d, e: b + (1 - b - d) / 2, threshold: null, measured: null, unit: '' });
  // Property functions: no b, d at one pose; a threshold (bound or range) and the measured value.
  const leaf = (n, depth, rule, threshold, measured, unit) => ({ node: n, depth, rule, b: null, d: null, e: null, threshold, measured, unit });
  return { type: 'explanation', node, chain: [
    row(node, 0, 'G-Prismatic & Movable', 0.7 * m, 0.05, null, null),
    row('G-Prismatic', 1, 'v_x^s > beta_B & v_y^a < beta_A', 0.8 * m, 0.04),
    leaf('v_x^s', 2, 'v_x^s > 0.050000', 0.05, 0.06 + distance, 'm'),
    leaf('v_y^a', 2, 'v_y^a < 0.120000', 0.12, 0.06, 'm'),
    row('Movable', 1, 'width < movable_max_extent & height < movable_max_extent', 0.88, 0.04),
    leaf('width', 2, 'width < 1.000000', 1.0, 0.8, 'm'),
    leaf('height', 2, 'height < 1.000000', 1.0, 0.06, 'm'),
  ] };
}

/** The built page: $AFFORD_WEB_DIR, else <repo>/build/web. */
function defaultRoot() { return resolve(process.env.AFFORD_WEB_DIR ?? join(here, '..', '..', 'build', 'web')); }

const PHASES = ['approach', 'close', 'move up', 'move aside', 'move down', 'release', 'retreat'];

/** Starts the mock; returns { url, port, close }. */
export async function startMock({ root = defaultRoot(), port = 8080, quiet = false } = {}) {
  const oacs = loadOacs();
  const clients = new Map(); // id → ws
  let nextClient = 1, control = null, scene = null, sceneId = 0, selection = null, running = null;
  let base = { position: [0.7, 0, 0], rotation: [1, 0, 0, 0] };
  const history = [];
  const log = (line) => broadcast({ type: 'log', time: iso(), line });
  const send = (ws, m) => { const t = JSON.stringify(m); ws.bytesOut += Buffer.byteLength(t); ws.send(t); };
  const broadcast = (m) => { for (const ws of clients.values()) send(ws, m); };
  const emptySelection = () => ({ primitive: null, oac: null, proposal: null, poses: [], proposed: [], undo: 0 });
  const stateMessage = () => ({ type: 'state', control, running: running?.oac ?? null,
    base,
    hands: [{ position: [0.95, -0.3, 1.05], rotation: [1, 0, 0, 0] }, { position: [0.95, 0.3, 1.05], rotation: [1, 0, 0, 0] }],
    selection: selection ?? emptySelection(), scene: sceneId });
  const primitive = (id) => scene?.find((p) => p.id === id);
  const fail = (ws, id, message) => send(ws, { type: 'error', id, message });
  const selectionMessage = () => ({ type: 'selection', ...selection });
  let proposals = null;

  function command(ws, id, c) {
    if (!c || typeof c.command !== 'string') return fail(ws, id, 'command: expected an object with a string "command"');
    switch (c.command) {
      case 'perceive': return runPipeline(ws, id);
      case 'select': {
        const p = primitive(c.primitive);
        if (!p) return fail(ws, id, `select: no primitive ${c.primitive} in scene ${sceneId}`);
        selection = { ...emptySelection(), primitive: p.id };
        broadcast(selectionMessage()); log(`selected #${p.id} (${p.type})`);
        break;
      }
      case 'oac': {
        const p = primitive(selection?.primitive);
        const o = oacs.find((x) => x.name === c.name);
        if (!p || !o) return fail(ws, id, `oac: ${!p ? 'nothing selected' : `no OAC '${c.name}'`}`);
        proposals = proposalsFor(p, o.name);
        const poses = proposals.list[0].poses;
        selection = { primitive: p.id, oac: o.name, proposal: 0, poses, proposed: poses, undo: 0 };
        history.length = 0;
        broadcast(proposals); broadcast(selectionMessage()); log(`${o.name} on #${p.id}: ${proposals.list.length} proposals`);
        break;
      }
      case 'proposal': {
        const q = proposals?.list[c.index ?? 0];
        if (!q || !selection?.oac) return fail(ws, id, `proposal: no proposal ${c.index}`);
        selection = { ...selection, proposal: c.index ?? 0, poses: q.poses, proposed: q.poses, undo: 0 };
        history.length = 0;
        broadcast(selectionMessage());
        break;
      }
      case 'pose': case 'shift': {
        if (!selection?.poses.length) return fail(ws, id, `${c.command}: no chosen pose`);
        const hand = c.hand ?? 0, poses = structuredClone(selection.poses);
        if (!poses[hand]) return fail(ws, id, `${c.command}: no hand ${hand}`);
        history.push(selection.poses);
        if (c.command === 'pose') {
          if (!Array.isArray(c.position) || !Array.isArray(c.rotation)) return fail(ws, id, 'command.pose: expected "position" and "rotation"');
          poses[hand] = { position: c.position, rotation: c.rotation };
        }
        else poses[hand].position = poses[hand].position.map((x, k) => x + c.delta[k]);
        selection = { ...selection, poses, undo: history.length };
        broadcast(selectionMessage()); log(`hand ${hand} ${c.command === 'pose' ? 'posed' : 'shifted'}`);
        break;
      }
      case 'base': {
        const p = c.position ?? base.position, yaw = c.yaw ?? 0;
        base = { position: [p[0], p[1], 0], rotation: [Math.cos(yaw / 2), 0, 0, Math.sin(yaw / 2)] };
        broadcast(stateMessage());
        break;
      }
      case 'execute': {
        if (!selection?.oac) return fail(ws, id, 'execute: no OAC chosen');
        if (running) return fail(ws, id, `execute: ${running.oac} is running`);
        execute(selection.oac, selection.primitive);
        break;
      }
      default: return fail(ws, id, `command: '${c.command}' is not a pilot command`);
    }
    send(ws, { type: 'ack', id });
  }

  function execute(oac, prim) {
    running = { oac, timers: [] };
    log(`executing ${oac} on #${prim}`);
    PHASES.forEach((phase, index) => running.timers.push(setTimeout(() =>
      broadcast({ type: 'progress', oac, phase, index, phases: PHASES.length, t: 0.4 * index }), 150 * index)));
    running.timers.push(setTimeout(() => {
      running = null;
      broadcast({ type: 'outcome', oac, primitive: prim, outcome: 'success', measured: 0.58, e_before: 0.82, e_after: 0.97,
        reason: 'displaced 0.58 m ≥ ½·carry' });
      log(`${oac} succeeded`);
    }, 150 * PHASES.length + 100));
  }

  function stop(by) {
    if (running) {
      running.timers.forEach(clearTimeout);
      broadcast({ type: 'outcome', oac: running.oac, primitive: selection?.primitive ?? 0, outcome: 'stopped', reason: 'emergency stop' });
      running = null;
    }
    broadcast({ type: 'stopped', by });
    log(`stop by client ${by}`);
  }

  function runPipeline(ws, id) {
    const t0 = Date.now();
    scene = scenePrimitives();
    sceneId += 1;
    selection = emptySelection();
    const stages = PIPELINE.map((name, i) => ({ name, ms: [12.5, 3.1, 40.2, 310.7, 95.4][i], captured: iso(t0 - 500) }));
    setTimeout(() => {
      broadcast({ type: 'scene', scene: sceneId, captured: iso(t0 - 500), stages, primitives: scene });
      broadcast(selectionMessage());
      log(`scene ${sceneId}: ${scene.length} primitives`);
      if (id !== undefined) send(ws, { type: 'ack', id });
    }, 200);
  }

  function handle(ws, m) {
    const { id } = m;
    if (m.type === 'hello') {
      const role = m.role === 'pilot' && control === null ? 'pilot' : 'viewer';
      if (role === 'pilot') { control = ws.client; broadcast({ type: 'control', pilot: control }); }
      send(ws, { type: 'welcome', protocol: 'afford.pilot/1', client: ws.client, role, world: 'walkman (mock)', robot: 'walkman',
        oacs, affordances: ['Grasp', 'Lift', 'Push', 'Pull', 'Lean', 'Hold', 'Support', 'Turn'],
        presets: ['default', 'thesis', 'region', 'none'], views: ['front', 'left', 'right'] });
      send(ws, stateMessage());
      if (scene) send(ws, { type: 'scene', scene: sceneId, captured: iso(), stages: [], primitives: scene });
      return;
    }
    if (m.type === 'stop') return stop(ws.client);
    if (m.type === 'ping') return send(ws, { type: 'pong', id });
    if (m.type === 'take_control') {
      if (control !== null && control !== ws.client) return fail(ws, id, `take_control: client ${control} is in control`);
      control = ws.client; return broadcast({ type: 'control', pilot: control });
    }
    if (m.type === 'release_control') {
      if (control === ws.client) { control = null; broadcast({ type: 'control', pilot: null }); }
      return;
    }
    const pilotOnly = ['command', 'pipeline', 'undo'];
    if (pilotOnly.includes(m.type) && control !== ws.client) return fail(ws, id, `viewers cannot send ${m.type}`);
    switch (m.type) {
      case 'pipeline': return runPipeline(ws, id);
      case 'command': return command(ws, id, m.command);
      case 'undo': {
        if (!history.length) return fail(ws, id, 'undo: nothing to undo');
        selection = { ...selection, poses: history.pop(), undo: history.length };
        broadcast(selectionMessage()); return send(ws, { type: 'ack', id });
      }
      case 'evaluate': {
        const ref = selection?.proposed[m.hand ?? 0]?.position;
        if (!ref || !m.pose?.position) return fail(ws, id, 'evaluate: no chosen pose or no "pose"');
        const distance = Math.hypot(...m.pose.position.map((x, k) => x - ref[k]));
        const b = 0.7 * Math.exp(-distance / 0.05), d = 0.1 + 0.5 * (1 - Math.exp(-distance / 0.05));
        return send(ws, { type: 'belief', id, hand: m.hand ?? 0, node: 'Lift', sample: 100 + Math.round(1000 * distance),
          distance: Math.min(distance, 0.004), b, d, u: 1 - b - d, e: b + (1 - b - d) / 2 });
      }
      case 'explain': {
        const ref = selection?.proposed[m.hand ?? 0]?.position, at = m.pose?.position ?? ref;
        if (!ref) return fail(ws, id, 'explain: no chosen pose');
        const o = oacs.find((x) => x.name === selection.oac);
        return send(ws, { ...explanation(o?.affordance ?? 'Lift', Math.hypot(...at.map((x, k) => x - ref[k]))), id });
      }
      case 'field': {
        const p = primitive(m.primitive);
        if (!p || !p.affordances.some((a) => a.node === m.affordance)) return fail(ws, id, `field: no ${m.affordance} on #${m.primitive}`);
        return send(ws, { ...fieldMessage(p, m.affordance), id });
      }
      case 'cloud':
        if (!scene || !STAGES.includes(m.stage)) return fail(ws, id, `cloud: no stage '${m.stage}' (or no scene yet)`);
        return send(ws, { ...cloudMessage(m.stage, scene), id });
      case 'image': return send(ws, { ...imageMessage(), id });
      default: return fail(ws, id, `'${m.type}' is not an afford.pilot/1 message`);
    }
  }

  const http = createServer((req, res) => {
    const path = new URL(req.url, 'http://x').pathname;
    const file = normalize(join(root, path === '/' ? 'index.html' : path));
    if (!file.startsWith(root) || !existsSync(file)) { res.writeHead(404); return res.end('not found'); }
    res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream' });
    res.end(readFileSync(file));
  });
  const wss = new WebSocketServer({ server: http, path: '/ws', maxPayload: 64 * 1024 });
  wss.on('connection', (ws) => {
    ws.client = nextClient++; ws.bytesOut = 0;
    clients.set(ws.client, ws);
    let last = 0;
    ws.stats = setInterval(() => { send(ws, { type: 'stats', bytes_out: ws.bytesOut, bytes_per_s: ws.bytesOut - last }); last = ws.bytesOut; }, 1000);
    ws.on('message', (data) => {
      let m;
      try { m = JSON.parse(String(data)); } catch { return fail(ws, undefined, 'message: not JSON'); }
      if (!m || typeof m.type !== 'string') return fail(ws, m?.id, 'message: expected an object with a string "type"');
      handle(ws, m);
    });
    ws.on('close', () => {
      clearInterval(ws.stats); clients.delete(ws.client);
      if (control === ws.client) { control = null; broadcast({ type: 'control', pilot: null }); }
    });
  });
  await new Promise((r) => http.listen(port, '127.0.0.1', r));
  const url = `http://127.0.0.1:${http.address().port}/`;
  if (!quiet) console.log(`mock afford.pilot/1 server: ${url} (root ${root})`);
  return { url, port: http.address().port,
    close: () => new Promise((r) => { for (const ws of clients.values()) ws.terminate(); wss.close(); http.close(r); }) };
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2), opt = (n) => (args.indexOf(n) >= 0 ? args[args.indexOf(n) + 1] : undefined);
  await startMock({ root: opt('--root') ? resolve(opt('--root')) : defaultRoot(), port: Number(opt('--port') ?? 8080) });
}
