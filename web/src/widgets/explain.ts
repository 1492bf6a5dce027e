// ★ Why this pose — the hierarchy's chain for the chosen pose (`explain`):
// from the OAC's affordance down to the property functions, each node's b
// and d, its thresholds and the measured widths, angles and extents.
import type { Context } from '../context';
import { byTestId, fmt, h } from '../dom';
import { beliefCss } from '../decode';

function values(v: number | number[] | null | undefined): string {
  if (v === null || v === undefined) return '';
  return Array.isArray(v) ? v.map((x) => fmt(x, 3)).join(' … ') : fmt(v, 3);
}

export function explainWidget(ctx: Context): void {
  const root = byTestId('widget-why');
  const head = h('div', { class: 'muted', testid: 'why-node' }, 'choose an OAC to see why its pose is believed');
  const body = h('tbody', { testid: 'why-chain' });
  root.append(head, h('table', { class: 'grid why' },
    h('thead', {}, h('tr', {}, ...['node', 'rule', 'b', 'd', 'E', 'threshold', 'measured'].map((t) => h('th', {}, t)))),
    body));
  ctx.client.on('explanation', (m) => {
    head.textContent = `${m.node}: ${m.chain.length} nodes, affordance → children → property functions`;
    body.replaceChildren(...m.chain.map((n) => {
      const e = n.e ?? (n.b !== null && n.d !== null ? n.b + 0.5 * (1 - n.b - n.d) : null);
      return h('tr', { class: 'why-row', testid: `why-${n.node}` },
        h('td', { style: `padding-left:${0.3 + 1.1 * n.depth}em` }, n.node), h('td', { class: 'muted rule' }, n.rule ?? ''),
        h('td', { class: 'r' }, fmt(n.b)), h('td', { class: 'r' }, fmt(n.d)),
        h('td', { class: 'r', style: e !== null ? `color:${beliefCss(e)}` : '' }, fmt(e, 3)),
        h('td', { class: 'r' }, values(n.threshold)),
        h('td', { class: 'r' }, `${values(n.measured)}${n.unit && n.measured != null ? ` ${n.unit}` : ''}`));
    }));
  });
}
