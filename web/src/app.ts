// app.ts — the pilot page (thesis Fig. 6.4): connects to afford.pilot/1,
// keeps the latest state, and wires the five widgets A–E, ★ Why this pose,
// ★ bandwidth, the control indicator and the emergency stop.
// window.afford is a small hook for the end-to-end tests (web/tests/e2e.mjs).
import { newState, type Context } from './context';
import { byTestId } from './dom';
import { PilotClient, socketUrl, type SceneMsg, type Selection, type Vec3, type Welcome } from './protocol';
import { SceneView } from './scene';
import { affordancesWidget } from './widgets/affordances';
import { executionWidget } from './widgets/execution';
import { explainWidget } from './widgets/explain';
import { pipelineWidget } from './widgets/pipeline';
import { setupWidget } from './widgets/setup';
import { statusWidgets } from './widgets/status';

/** Fills what a server may leave out, so that the widgets can rely on lists. */
function normalScene(s: SceneMsg): SceneMsg {
  return { ...s, stages: s.stages ?? [],
    primitives: (s.primitives ?? []).map((p) => ({ ...p, affordances: p.affordances ?? [] })) };
}
function normalSelection(s: Partial<Selection>): Selection {
  return { type: 'selection', primitive: s.primitive ?? null, oac: s.oac ?? null, proposal: s.proposal ?? null,
    poses: s.poses ?? [], proposed: s.proposed ?? [], undo: s.undo ?? 0 };
}

function normalWelcome(w: Welcome): Welcome {
  const oacs = (w.oacs ?? []).map((o) => (typeof o === 'string' ? { name: o, kind: '', affordance: '' } : o));
  return { ...w, oacs, affordances: w.affordances ?? [], presets: w.presets ?? [], views: w.views ?? [] };
}

function main(): void {
  const client = new PilotClient(socketUrl(window.location));
  const view = new SceneView(byTestId('widget-c'));
  const subscribers: ((what: string) => void)[] = [];
  const ctx: Context = {
    client, view, state: newState(),
    log: () => {},
    changed: (what) => subscribers.forEach((fn) => fn(what)),
    listen: (fn) => { subscribers.push(fn); },
  };
  const { state } = ctx;

  client.on('welcome', (m) => {
    const w = normalWelcome(m);
    state.welcome = w;
    byTestId('world').textContent = `${w.world} · ${w.robot} · ${w.protocol}`;
    ctx.changed('welcome');
    ctx.changed('control');
    ctx.log(`welcome: client ${w.client} as ${w.role}`);
  });
  client.on('state', (s) => {
    // A `state` without the control (null) does not override a welcome as pilot; `control` messages do.
    if (s.control != null || state.welcome?.role !== 'pilot') state.control = s.control ?? null;
    else state.control = state.welcome.client;
    state.running = s.running ?? null; state.base = s.base; state.hands = s.hands ?? [];
    view.setRobot(s.base ?? null, state.hands);
    ctx.changed('control');
    if (s.selection) { state.selection = normalSelection(s.selection); ctx.changed('selection'); }
  });
  client.on('control', (c) => { state.control = c.pilot; ctx.changed('control'); });
  client.on('scene', (m) => {
    const s = normalScene(m);
    state.scene = s;
    view.setPrimitives(s.primitives);
    // The field shown is of the previous scene: fetch it again (new evidence) or drop it.
    const f = state.field;
    if (f && s.primitives.some((p) => p.id === f.primitive)) client.send({ type: 'field', ...f });
    else if (f) { state.field = null; view.setField(null); }
    ctx.changed('scene');
  });
  client.on('selection', (m) => {
    const s = normalSelection(m);
    const changedPrimitive = s.primitive !== state.selection?.primitive;
    state.selection = s;
    view.highlight(s.primitive);
    if (changedPrimitive && s.primitive !== null) view.focus(s.primitive);
    if (changedPrimitive && state.field && state.field.primitive !== s.primitive) { state.field = null; view.setField(null); }
    ctx.changed('selection');
  });
  view.onPick = (id) => {
    if (id !== null) client.send({ type: 'command', command: { command: 'select', primitive: id } });
  };

  pipelineWidget(ctx);
  setupWidget(ctx);
  affordancesWidget(ctx);
  executionWidget(ctx);
  explainWidget(ctx);
  statusWidgets(ctx);

  const role = new URLSearchParams(window.location.search).get('role') === 'viewer' ? 'viewer' : 'pilot';
  client.onOpen = () => client.send({ type: 'hello', role, bandwidth: 'low' });
  client.connect();

  (window as unknown as { afford: unknown }).afford = {
    client, state, view,
    nudge: (dx: number, dy: number, dz: number) => view.nudge([dx, dy, dz] as Vec3),
    screenOf: (id: number) => view.screenOf(id),
    screenOfPoint: (x: number, y: number, z: number) => view.screenOfPoint([x, y, z] as Vec3),
    gizmoScreen: () => view.gizmoScreen(),
    fieldPoints: () => view.fieldPoints(),
    cloudStages: () => view.cloudStages(),
  };
}

main();
