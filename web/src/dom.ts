// dom.ts — a few DOM helpers shared by the widgets.

type Attrs = Record<string, string | number | boolean | ((e: Event) => void) | undefined>;

/** Creates an element: attributes (`testid` becomes data-testid, `on…`
 *  functions become listeners) and children (strings become text). */
export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Attrs = {},
  ...children: (Node | string | null)[]): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === false) continue;
    if (typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k === 'testid') el.dataset.testid = String(v);
    else if (k === 'class') el.className = String(v);
    else if (k === 'value') (el as HTMLInputElement).value = String(v);
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children) if (c !== null) el.append(c);
  return el;
}

/** The element with data-testid `id` (the page's static layout). */
export function byTestId(id: string): HTMLElement {
  const el = document.querySelector<HTMLElement>(`[data-testid="${id}"]`);
  if (!el) throw new Error(`page: no element with data-testid "${id}"`);
  return el;
}

export function fmt(x: number | null | undefined, digits = 2): string {
  return typeof x === 'number' && Number.isFinite(x) ? x.toFixed(digits) : '–';
}

/** The time of day of an ISO timestamp (hh:mm:ss.mmm), or the text itself. */
export function timeOfDay(iso: string | undefined): string {
  if (!iso) return '–';
  const m = /T(\d\d:\d\d:\d\d(\.\d+)?)/.exec(iso);
  return m ? m[1] : iso;
}

export function numberInput(testid: string, value: number, step = 0.01): HTMLInputElement {
  return h('input', { type: 'number', step, value, testid, class: 'num' });
}
