// decode.ts — the quantised arrays of `field` and `cloud` messages
// (docs/PILOT.md: base64, little-endian) and the belief colour map.
import type { CloudMsg, FieldMsg, Vec3 } from './protocol';

export function base64Bytes(text: string): Uint8Array {
  const raw = atob(text);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
  return out;
}

/** origin + scale · q for each of `count` quantised x, y, z triples. */
function dequantise(view: DataView, count: number, origin: Vec3, scale: number, signed: boolean): Float32Array {
  const out = new Float32Array(count * 3);
  const n = Math.min(count * 3, Math.floor(view.byteLength / 2));
  for (let i = 0; i < n; i++) {
    const q = signed ? view.getInt16(2 * i, true) : view.getUint16(2 * i, true);
    out[i] = origin[i % 3] + scale * q;
  }
  return out;
}

function viewOf(text: string): DataView {
  const bytes = base64Bytes(text);
  return new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
}

export interface DecodedField { positions: Float32Array; values: Uint8Array; }
export function decodeField(m: FieldMsg): DecodedField {
  const positions = dequantise(viewOf(m.positions), m.contacts, m.origin, m.scale, false);
  return { positions, values: base64Bytes(m.values).subarray(0, m.contacts) };
}

export interface DecodedCloud { points: Float32Array; labels: Int16Array | null; }
export function decodeCloud(m: CloudMsg): DecodedCloud {
  const points = dequantise(viewOf(m.points), m.count, m.origin, m.scale, true);
  let labels: Int16Array | null = null;
  if (m.labels) {
    const v = viewOf(m.labels);
    labels = new Int16Array(Math.min(m.count, v.byteLength >> 1));
    for (let i = 0; i < labels.length; i++) labels[i] = v.getInt16(2 * i, true);
  }
  return { points, labels };
}

/** Thesis Fig. 4.4: red (refuted, E = 0) through yellow (unknown, 0.5) to
 *  green (supported, 1); returns r, g, b in 0..1. */
export function beliefColour(e: number): Vec3 {
  const t = Math.min(1, Math.max(0, e));
  return t < 0.5 ? [1, 2 * t, 0] : [2 * (1 - t), 1, 0];
}

/** A CSS colour for an expectation value (tables, readouts). */
export function beliefCss(e: number): string {
  const [r, g, b] = beliefColour(e);
  return `rgb(${Math.round(r * 220)}, ${Math.round(g * 200)}, ${Math.round(b * 255)})`;
}

/** A stable distinct colour per segment label. */
export function labelColour(label: number): Vec3 {
  const h = ((label * 0.618034) % 1 + 1) % 1;
  const f = (n: number) => {
    const k = (n + h * 6) % 6;
    return 0.85 - 0.7 * Math.max(0, Math.min(k, 4 - k, 1));
  };
  return [f(5), f(3), f(1)];
}
