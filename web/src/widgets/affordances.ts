// Widget D — affordances and OACs (thesis Fig. 6.8): per primitive its
// affordances (max E and the count of samples above ½); selecting one shows
// its belief field in the 3D view; the OACs for the selected primitive, and
// the chosen OAC's proposals ranked.
import type { Context } from '../context';
import { byTestId, fmt, h } from '../dom';
import { beliefCss } from '../decode';
import type { Primitive } from '../protocol';

export function affordancesWidget(ctx: Context): void {
  const root = byTestId('widget-d');
  const prims = h('ul', { class: 'list', testid: 'primitive-list' });
  const oacs = h('ul', { class: 'list', testid: 'oac-list' });
  const proposals = h('tbody', { testid: 'proposal-list' });
  const filters = h('div', { class: 'muted', testid: 'proposal-filters' });
  root.append(h('h3', {}, 'Primitives and affordances'), prims,
    h('h3', {}, 'OACs for the selection'), oacs,
    h('h3', {}, 'Proposals'),
    h('table', { class: 'grid' }, h('thead', {}, h('tr', {}, ...['#', 'b', 'd', 'u', 'E'].map((t) => h('th', {}, t)))),
      proposals), filters);

  const select = (p: Primitive) => ctx.client.send({ type: 'command', command: { command: 'select', primitive: p.id } });
  const showField = (p: Primitive, node: string) => {
    ctx.state.field = { primitive: p.id, affordance: node };
    ctx.client.send({ type: 'field', primitive: p.id, affordance: node });
    ctx.changed('field');
  };

  const renderPrimitives = () => {
    const s = ctx.state.scene, sel = ctx.state.selection?.primitive ?? null, f = ctx.state.field;
    prims.replaceChildren(...(s?.primitives ?? []).map((p) => {
      const affs = [...p.affordances].sort((a, b) => b.max_e - a.max_e).map((a) => h('li', {
        class: `aff${f && f.primitive === p.id && f.affordance === a.node ? ' on' : ''}`,
        testid: `affordance-${p.id}-${a.node}`,
        onclick: (e: Event) => { e.stopPropagation(); if (p.id !== sel) select(p); showField(p, a.node); },
      }, h('span', {}, a.node), h('span', { class: 'val', style: `color:${beliefCss(a.max_e)}` }, fmt(a.max_e)),
      h('span', { class: 'muted' }, `${a.above_half} > ½`)));
      return h('li', { class: `prim${p.id === sel ? ' on' : ''}`, testid: `primitive-${p.id}`, onclick: () => select(p) },
        h('div', { class: 'head', testid: `primitive-${p.id}-head` }, `#${p.id} ${p.type}${p.name ? ` — ${p.name}` : ''}`), h('ul', {}, ...affs));
    }));
  };

  const renderOacs = () => {
    const s = ctx.state, sel = s.selection;
    const p = s.scene?.primitives.find((x) => x.id === sel?.primitive);
    if (!p || !s.welcome) { oacs.replaceChildren(h('li', { class: 'muted' }, 'select a primitive')); return; }
    // An OAC whose affordance the welcome did not name is listed last.
    const rows = s.welcome.oacs.map((o) => ({ o, a: p.affordances.find((a) => a.node === o.affordance) }))
      .filter((r) => r.a !== undefined || !r.o.affordance)
      .sort((x, y) => (y.a?.max_e ?? -1) - (x.a?.max_e ?? -1));
    oacs.replaceChildren(...rows.map(({ o, a }) => h('li', {
      class: `oac${sel?.oac === o.name ? ' on' : ''}`, testid: `oac-${o.name}`,
      onclick: () => ctx.client.send({ type: 'command', command: { command: 'oac', name: o.name } }),
    }, h('span', {}, o.name), h('span', { class: 'muted' }, `${o.kind}, ${o.affordance}`),
    h('span', { class: 'val', style: a ? `color:${beliefCss(a.max_e)}` : '' }, fmt(a?.max_e)))));
    if (rows.length === 0) oacs.replaceChildren(h('li', { class: 'muted' }, 'no OAC for these affordances'));
  };

  const renderProposals = () => {
    const pr = ctx.state.proposals, sel = ctx.state.selection;
    const current = pr && sel && pr.primitive === sel.primitive && pr.oac === sel.oac ? pr : null;
    proposals.replaceChildren(...(current?.list ?? []).map((q, i) => h('tr', {
      class: sel?.proposal === i ? 'on' : '', testid: `proposal-${i}`,
      onclick: () => ctx.client.send({ type: 'command', command: { command: 'proposal', index: i } }),
    }, h('td', {}, String(q.rank)), h('td', { class: 'r' }, fmt(q.b)), h('td', { class: 'r' }, fmt(q.d)),
    h('td', { class: 'r' }, fmt(q.u)), h('td', { class: 'r', style: `color:${beliefCss(q.e)}` }, fmt(q.e, 3)))));
    filters.textContent = current && current.filters.length
      ? `filtered: ${current.filters.map((f) => `${f.name} −${f.removed}`).join(', ')}` : '';
  };

  ctx.client.on('proposals', (m) => { ctx.state.proposals = m; renderProposals(); });
  ctx.listen((what) => {
    if (what === 'scene' || what === 'selection' || what === 'field') renderPrimitives();
    if (what === 'scene' || what === 'selection') { renderOacs(); renderProposals(); }
  });
  ctx.client.on('field', (m) => {
    const f = ctx.state.field;
    if (f && f.primitive === m.primitive && f.affordance === m.affordance) ctx.view.setField(m);
    ctx.log(`field ${m.affordance} on #${m.primitive}: ${m.contacts} contacts`);
  });
  renderOacs();
}
