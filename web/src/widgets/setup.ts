// Widget B — visualisation setup and camera image (thesis Fig. 6.6): each
// stage's cloud switched on and coloured (a `cloud` request only when
// switched on; clouds are never pushed), and the head camera's depth image.
import type { Context } from '../context';
import { byTestId, h } from '../dom';
import { STAGES, type Stage } from '../protocol';

const STAGE_COLOURS: Record<Stage, string> = {
  captured: '#b0b0b0', transformed: '#7fb2ff', filtered: '#ffd27f', segmented: '#ff8fa3', labelled: '#9fe39f',
};

export function setupWidget(ctx: Context): void {
  const root = byTestId('widget-b');
  const on = new Map<Stage, HTMLInputElement>();
  const colour = new Map<Stage, HTMLInputElement>();
  const counts = new Map<Stage, HTMLElement>();
  const rows = STAGES.map((s) => {
    const box = h('input', { type: 'checkbox', testid: `cloud-toggle-${s}` });
    const col = h('input', { type: 'color', value: STAGE_COLOURS[s], testid: `cloud-colour-${s}` });
    const n = h('td', { class: 'r muted', testid: `cloud-count-${s}` }, '');
    on.set(s, box); colour.set(s, col); counts.set(s, n);
    box.addEventListener('change', () => {
      if (box.checked) request(s);
      else { ctx.view.removeCloud(s); n.textContent = ''; }
    });
    col.addEventListener('input', () => { if (box.checked) request(s); });
    return h('tr', {}, h('td', {}, h('label', {}, box, s)), h('td', {}, col), n);
  });
  const request = (s: Stage) => { counts.get(s)!.textContent = '…'; ctx.client.send({ type: 'cloud', stage: s }); };

  const img = h('img', { testid: 'camera-image', alt: 'head camera (depth)' });
  const imgInfo = h('div', { class: 'muted', testid: 'camera-info' }, 'no image requested');
  const auto = h('input', { type: 'checkbox', testid: 'camera-auto' });
  const update = h('button', { testid: 'camera-update' }, 'Update image');
  update.addEventListener('click', () => ctx.client.send({ type: 'image' }));

  root.append(
    h('h3', {}, 'Camera image'), h('div', { class: 'camera' }, img), imgInfo,
    h('div', { class: 'row' }, update, h('label', {}, auto, 'after each scene')),
    h('h3', {}, 'Point clouds'),
    h('table', { class: 'grid', testid: 'cloud-setup' }, h('tbody', {}, ...rows)));

  ctx.client.on('cloud', (m) => {
    if (!on.get(m.stage)?.checked) return;
    ctx.view.setCloud(m, colour.get(m.stage)!.value);
    counts.get(m.stage)!.textContent = `${m.count} pts`;
  });
  ctx.client.on('image', (m) => {
    img.src = `data:image/png;base64,${m.png}`;
    imgInfo.textContent = `${m.width} × ${m.height} depth`;
  });
  ctx.client.on('scene', () => {
    for (const s of STAGES) if (on.get(s)!.checked) request(s);
    if (auto.checked) ctx.client.send({ type: 'image' });
  });
}
