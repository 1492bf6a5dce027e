// Widget A — pipeline control (thesis Fig. 6.5): source, view, crop box,
// segmentation preset, one-shot or continuous, and per stage the capture
// time of the frame that last passed it and its time in ms.
import { inControl, type Context } from '../context';
import { byTestId, fmt, h, numberInput, timeOfDay } from '../dom';
import type { Crop, Vec3 } from '../protocol';

const CROP_MIN: Vec3 = [-1, -2, 0];
const CROP_MAX: Vec3 = [3, 2, 2.5];

export function pipelineWidget(ctx: Context): void {
  const root = byTestId('widget-a');
  const source = h('select', { testid: 'pipeline-source' },
    h('option', { value: 'camera' }, 'head camera'), h('option', { value: 'file' }, 'cloud file'));
  const file = h('input', { type: 'text', testid: 'pipeline-file', placeholder: 'cloud path (.pcd, .ply)', disabled: true });
  const view = h('select', { testid: 'pipeline-view' }, h('option', { value: '' }, 'all views, registered'));
  const preset = h('select', { testid: 'pipeline-preset' });
  const cropOn = h('input', { type: 'checkbox', testid: 'pipeline-crop' });
  const cropMin = CROP_MIN.map((v, i) => numberInput(`crop-min-${i}`, v, 0.1));
  const cropMax = CROP_MAX.map((v, i) => numberInput(`crop-max-${i}`, v, 0.1));
  const continuous = h('input', { type: 'checkbox', testid: 'pipeline-continuous' });
  const run = h('button', { testid: 'pipeline-run', class: 'primary', 'data-pilot-only': true }, 'Run pipeline');
  const stages = h('tbody', { testid: 'pipeline-stages' });
  const summary = h('div', { class: 'muted', testid: 'pipeline-summary' }, 'no scene yet');

  source.addEventListener('change', () => { file.disabled = source.value !== 'file'; });
  // Continuous: the page asks again as soon as its last scene is in, while the
  // box is ticked, this page is in control and no OAC runs. Each scene is new
  // (its selection too): continuous is for watching; untick it to act.
  let pending = false;
  const send = (): void => {
    const crop: Crop | undefined = cropOn.checked
      ? { min: cropMin.map((e) => Number(e.value)) as Vec3, max: cropMax.map((e) => Number(e.value)) as Vec3 }
      : undefined;
    const src = source.value === 'file' ? 'file' : 'camera';
    ctx.client.send({ type: 'pipeline', source: src, view: view.value, file: src === 'file' ? file.value : undefined,
      crop, preset: preset.value || 'default', continuous: continuous.checked });
    ctx.log(`pipeline: ${src}${view.value ? ` ${view.value}` : ''}, preset ${preset.value || 'default'}` +
      `${crop ? ', cropped' : ''}${continuous.checked ? ', continuous' : ', one shot'}`);
    summary.textContent = 'running…';
    pending = true;
  };
  run.addEventListener('click', send);

  root.append(
    h('div', { class: 'form' },
      h('label', {}, 'source', source), h('label', {}, 'file', file),
      h('label', {}, 'view', view), h('label', {}, 'preset', preset),
      h('label', {}, cropOn, 'crop box'),
      h('div', { class: 'crop' }, 'min', ...cropMin), h('div', { class: 'crop' }, 'max', ...cropMax),
      h('label', {}, continuous, 'continuous')),
    run, summary,
    h('table', { class: 'grid' }, h('thead', {}, h('tr', {}, h('th', {}, 'stage'), h('th', {}, 'captured'),
      h('th', {}, 'ms'))), stages));

  ctx.listen((what) => {
    const w = ctx.state.welcome;
    if (what !== 'welcome' || !w) return;
    view.replaceChildren(h('option', { value: '' }, 'all views, registered'),
      ...w.views.map((v) => h('option', { value: v }, v)));
    preset.replaceChildren(...w.presets.map((p) => h('option', { value: p }, p)));
    const def = w.presets.indexOf('default');
    if (def >= 0) preset.selectedIndex = def;
  });
  ctx.listen((what) => {
    const s = ctx.state.scene;
    if (what !== 'scene' || !s) return;
    stages.replaceChildren(...s.stages.map((st) => h('tr', { testid: `stage-${st.name}` },
      h('td', {}, st.name), h('td', {}, timeOfDay(st.captured)), h('td', { class: 'r' }, fmt(st.ms, 1)))));
    summary.textContent = `scene ${s.scene}: ${s.primitives.length} primitives, captured ${timeOfDay(s.captured)}`;
    if (!pending) return;
    pending = false;
    if (continuous.checked && inControl(ctx.state) && !ctx.state.running) send();
  });
}
