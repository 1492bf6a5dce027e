// Widget E — OAC parameters and execution (thesis Fig. 6.9): the chosen
// poses drawn as hands with a 6-DoF gizmo on one; b, d, u and E at the
// adjusted pose live while it moves (`evaluate`, at most 20 per second); on
// release a `pose` command; task parameters; execute with its status; undo;
// the event log.
import { type Context, inControl } from '../context';
import { byTestId, fmt, h, numberInput, timeOfDay } from '../dom';
import { beliefCss } from '../decode';
import type { OacParameter, Pose } from '../protocol';

const EVALUATE_MS = 50;

/** Calls `send` at most once per `ms`, always with the latest value (the
 *  last one of a burst is sent when the interval ends). */
export function throttle<T>(ms: number, send: (v: T) => void): { push(v: T): void; flush(): void } {
  let last = 0, pending: T | undefined, timer: ReturnType<typeof setTimeout> | null = null;
  const fire = () => { timer = null; if (pending !== undefined) { last = performance.now(); send(pending); pending = undefined; } };
  return {
    push(v: T) {
      pending = v;
      const wait = last + ms - performance.now();
      if (wait <= 0) fire(); else if (!timer) timer = setTimeout(fire, wait);
    },
    flush() { if (timer) { clearTimeout(timer); timer = null; } pending = undefined; },
  };
}

function poseText(p: Pose | undefined): string {
  return p ? `(${p.position.map((x) => x.toFixed(3)).join(', ')})` : '–';
}

export function executionWidget(ctx: Context): void {
  const root = byTestId('widget-e');
  const handButtons = h('div', { class: 'row', testid: 'hand-select' });
  const mode = h('select', { testid: 'gizmo-mode' }, h('option', { value: 'translate' }, 'move'),
    h('option', { value: 'rotate' }, 'rotate'));
  const poseInfo = h('div', { class: 'mono', testid: 'pose-readout' }, '–');
  const cells = { b: h('td', {}), d: h('td', {}), u: h('td', {}), e: h('td', {}) };
  const beliefInfo = h('div', { class: 'muted', testid: 'belief-info' }, 'move the gizmo to evaluate');
  const undo = h('button', { testid: 'undo' }, 'Undo');
  const params = h('div', { class: 'form', testid: 'task-parameters' });
  const execute = h('button', { class: 'primary', testid: 'execute' }, 'Execute');
  const status = h('div', { class: 'status idle', testid: 'exec-status' }, 'idle');
  const outcome = h('div', { class: 'muted', testid: 'exec-outcome' });
  const log = h('ol', { class: 'log', testid: 'event-log' });
  // The robot's base on the floor (x, y in m, yaw in degrees): the `base`
  // command; reach filters and the head views follow it.
  const baseIn = [numberInput('base-x', 0, 0.05), numberInput('base-y', 0, 0.05), numberInput('base-yaw', 0, 5)];
  const setBase = h('button', { testid: 'base-set', 'data-pilot-only': true }, 'Set base');
  setBase.addEventListener('click', () => {
    const [x, y, yaw] = baseIn.map((i) => Number(i.value));
    ctx.client.send({ type: 'command', command: { command: 'base', position: [x, y, 0], yaw: (yaw * Math.PI) / 180 } });
    ctx.log(`base: (${x.toFixed(2)}, ${y.toFixed(2)}), yaw ${yaw.toFixed(0)}°`);
  });
  root.append(
    h('div', { class: 'row' }, 'hand', handButtons, mode, undo), poseInfo,
    h('table', { class: 'grid belief', testid: 'belief-readout' },
      h('thead', {}, h('tr', {}, ...['b', 'd', 'u', 'E'].map((t) => h('th', {}, t)))),
      h('tbody', {}, h('tr', {}, cells.b, cells.d, cells.u, cells.e))), beliefInfo,
    h('h3', {}, 'Task parameters'), params,
    h('div', { class: 'row' }, execute, status), outcome,
    h('h3', {}, 'Robot base'), h('div', { class: 'crop', testid: 'base-form' }, 'x, y, yaw°', ...baseIn, setBase),
    h('h3', {}, 'Event log'), log);
  ctx.listen((what) => {  // show where the base is, unless the pilot is typing there
    const b = ctx.state.base;
    if (what !== 'control' || !b || baseIn.includes(document.activeElement as HTMLInputElement)) return;
    const [w, , , z] = b.rotation;
    baseIn[0].value = b.position[0].toFixed(2);
    baseIn[1].value = b.position[1].toFixed(2);
    baseIn[2].value = ((2 * Math.atan2(z, w) * 180) / Math.PI).toFixed(0);
  });

  ctx.log = (line: string) => {
    log.prepend(h('li', { class: 'log-line' }, h('span', { class: 'muted' }, timeOfDay(new Date().toISOString())), ' ', line));
    while (log.children.length > 200) log.lastChild!.remove();
  };
  ctx.client.on('log', (m) => {
    log.prepend(h('li', { class: 'log-line server' }, h('span', { class: 'muted' }, timeOfDay(m.time)), ' ', m.line));
  });
  ctx.client.on('error', (m) => ctx.log(`error: ${m.message}`));

  const evaluate = throttle<{ hand: number; pose: Pose }>(EVALUATE_MS,
    (v) => ctx.client.send({ type: 'evaluate', hand: v.hand, pose: v.pose }));
  ctx.view.gizmoEvents = {
    start: () => { beliefInfo.textContent = 'adjusting…'; },
    move: (hand, pose) => { poseInfo.textContent = poseText(pose); evaluate.push({ hand, pose }); },
    end: (hand, pose) => {
      evaluate.flush();
      ctx.client.send({ type: 'evaluate', hand, pose });
      ctx.client.send({ type: 'command', command: { command: 'pose', hand, ...pose } });
      ctx.client.send({ type: 'explain', hand, pose });
      ctx.log(`pose of hand ${hand} set to ${poseText(pose)}`);
    },
  };
  ctx.client.on('belief', (m) => {
    cells.b.textContent = fmt(m.b); cells.d.textContent = fmt(m.d); cells.u.textContent = fmt(m.u);
    cells.e.textContent = fmt(m.e, 3); cells.e.style.color = beliefCss(m.e);
    beliefInfo.textContent = `${m.node}, sample ${m.sample} at ${(1000 * m.distance).toFixed(0)} mm`;
  });

  mode.addEventListener('change', () => ctx.view.setGizmoMode(mode.value === 'rotate' ? 'rotate' : 'translate'));
  undo.addEventListener('click', () => ctx.client.send({ type: 'undo' }));
  execute.addEventListener('click', () => {
    const values: Record<string, number> = {};
    for (const el of params.querySelectorAll<HTMLInputElement>('input[data-name]')) {
      if (el.value !== el.dataset.default) values[el.dataset.name!] = Number(el.value);
    }
    ctx.client.send({ type: 'command', command: { command: 'execute', parameters: values } });
    setStatus('progress', 'requested…');
    outcome.textContent = '';
  });
  const setStatus = (cls: string, text: string) => { status.className = `status ${cls}`; status.textContent = text; };
  ctx.client.on('progress', (m) => setStatus('progress', `in progress: ${m.phase} (${m.index + 1}/${m.phases}), ${fmt(m.t, 1)} s`));
  ctx.client.on('outcome', (m) => {
    const good = m.outcome === 'success' || m.outcome === 'confirmed';
    setStatus(good ? 'success' : m.outcome === 'stopped' ? 'stopped' : 'failed', m.outcome);
    outcome.textContent = `${m.oac} on #${m.primitive}: E ${fmt(m.e_before, 3)} → ${fmt(m.e_after, 3)}` +
      `${m.measured !== undefined ? `, measured ${fmt(m.measured, 3)}` : ''}${m.reason ? ` — ${m.reason}` : ''}`;
    ctx.log(`outcome of ${m.oac}: ${m.outcome}`);
  });
  ctx.client.on('stopped', (m) => { setStatus('stopped', 'stopped'); ctx.log(`emergency stop by client ${m.by}`); });

  const renderParams = (list: OacParameter[]) => params.replaceChildren(...list.map((p) => h('label', {
    title: p.description ?? '',
  }, `${p.name}${p.unit ? ` (${p.unit})` : ''}`, h('input', {
    type: 'number', class: 'num', value: p.value, min: p.min, max: p.max, step: 'any',
    testid: `param-${p.name}`, 'data-name': p.name, 'data-default': String(p.value),
  }))));
  const renderHands = () => {
    const sel = ctx.state.selection;
    const n = sel?.poses.length ?? 0;
    if (ctx.state.hand >= n) ctx.state.hand = 0;
    handButtons.replaceChildren(...Array.from({ length: n }, (_, i) => h('button', {
      class: i === ctx.state.hand ? 'on' : '', testid: `hand-${i}`,
      onclick: () => { ctx.state.hand = i; ctx.changed('hand'); },
    }, i === 0 ? 'first' : 'second')));
    ctx.view.setPoses(sel?.poses ?? [], sel?.proposed ?? [], ctx.state.hand);
    poseInfo.textContent = poseText(sel?.poses[ctx.state.hand]);
    undo.textContent = `Undo (${sel?.undo ?? 0})`;
    undo.disabled = !inControl(ctx.state) || !sel || sel.undo === 0;
    const oac = ctx.state.welcome?.oacs.find((o) => o.name === sel?.oac);
    execute.disabled = !inControl(ctx.state) || !sel || !sel.oac || n === 0;
    if (params.dataset.oac !== (oac?.name ?? '')) {
      params.dataset.oac = oac?.name ?? '';
      renderParams(oac?.parameters ?? []);
      if (oac && !oac.parameters) params.append(h('div', { class: 'muted' }, 'the OAC\'s defaults'));
    }
  };
  ctx.listen((what) => {
    if (what === 'control' && ctx.state.running && status.classList.contains('idle')) {
      setStatus('progress', `in progress: ${ctx.state.running}`);
    }
    if (what === 'control') renderHands();  // the buttons follow the control
    if (what !== 'selection' && what !== 'hand') return;
    renderHands();
    const sel = ctx.state.selection, pose = sel?.poses[ctx.state.hand];
    if (pose) {
      ctx.client.send({ type: 'evaluate', hand: ctx.state.hand, pose });
      ctx.client.send({ type: 'explain', hand: ctx.state.hand, pose });
    }
  });
  renderHands();
}
