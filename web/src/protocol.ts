// protocol.ts — the messages of afford.pilot/1 (docs/PILOT.md) as types, and
// the WebSocket client that sends them and dispatches the replies by type.
// Field names mirror docs/PILOT.md; optional ones are those the document
// leaves open (shape fields, OAC parameters) or that a server may omit.

export type Vec3 = [number, number, number];
/** Quaternion (w, x, y, z), as everywhere in afford (SPEC §3). */
export type Quat = [number, number, number, number];
export interface Pose { position: Vec3; rotation: Quat; }

export type Stage = 'captured' | 'transformed' | 'filtered' | 'segmented' | 'labelled';
export const STAGES: Stage[] = ['captured', 'transformed', 'filtered', 'segmented', 'labelled'];

export interface OacParameter {
  name: string; value: number; min?: number; max?: number; unit?: string; description?: string;
}
export interface OacInfo { name: string; kind: string; affordance: string; parameters?: OacParameter[]; }

export interface PrimitiveAffordance { node: string; max_e: number; above_half: number; }
/** Type-specific fields: afford.primitives/1 names (normal, polygon, thickness;
 *  point/center, axis, radius, length/height; center, radius; center, axes, half). */
export interface Shape {
  normal?: Vec3; polygon?: Vec3[]; thickness?: number;
  point?: Vec3; center?: Vec3; axis?: Vec3; radius?: number; length?: number; height?: number;
  axes?: Vec3[]; half?: Vec3;
}
export interface Box { center: Vec3; axes: Vec3[]; half: Vec3; }
export interface Primitive {
  id: number; type: string; name?: string; box: Box; shape?: Shape; affordances: PrimitiveAffordance[];
}
export interface StageTiming { name: string; ms: number; captured: string; }

export interface Proposal { rank: number; poses: Pose[]; b: number; d: number; u: number; e: number; }
export interface ChainNode {
  /** b, d, e are null where the node has no value at one pose (property
   *  functions, pair nodes); threshold is a bound or a [lo, hi] range. */
  node: string; depth: number; rule?: string; b: number | null; d: number | null; e?: number | null;
  threshold?: number | number[] | null; measured?: number | number[] | null; unit?: string;
}

export interface Welcome {
  type: 'welcome'; protocol: string; client: number; role: 'pilot' | 'viewer'; world: string; robot: string;
  oacs: OacInfo[]; affordances: string[]; presets: string[]; views: string[];
}
export interface Selection {
  type: 'selection'; primitive: number | null; oac: string | null; proposal: number | null;
  poses: Pose[]; proposed: Pose[]; undo: number;
}
export interface StateMsg {
  type: 'state'; control: number | null; running: string | null; base: Pose; hands: Pose[];
  selection?: Omit<Selection, 'type'> | null; scene: number;
}
export interface ControlMsg { type: 'control'; pilot: number | null; }
export interface SceneMsg {
  type: 'scene'; scene: number; captured: string; stages: StageTiming[]; primitives: Primitive[];
}
export interface ProposalsMsg {
  type: 'proposals'; primitive: number; oac: string; list: Proposal[];
  filters: { name: string; removed: number; example?: string }[];
}
export interface BeliefMsg {
  type: 'belief'; id?: number; hand: number; node: string; sample: number; distance: number;
  b: number; d: number; u: number; e: number;
}
export interface ExplanationMsg { type: 'explanation'; id?: number; node: string; chain: ChainNode[]; }
export interface FieldMsg {
  type: 'field'; id?: number; primitive: number; affordance: string; contacts: number;
  origin: Vec3; scale: number; positions: string; values: string;
}
export interface CloudMsg {
  type: 'cloud'; id?: number; stage: Stage; count: number; origin: Vec3; scale: number; points: string; labels?: string;
}
export interface ImageMsg { type: 'image'; id?: number; width: number; height: number; png: string; }
export interface ProgressMsg { type: 'progress'; oac: string; phase: string; index: number; phases: number; t: number; }
export interface OutcomeMsg {
  type: 'outcome'; oac: string; primitive: number; outcome: string; measured?: number;
  e_before?: number; e_after?: number; reason?: string;
}
export interface StoppedMsg { type: 'stopped'; by: number; }
export interface LogMsg { type: 'log'; time: string; line: string; }
export interface StatsMsg { type: 'stats'; bytes_out: number; bytes_per_s: number; }
export interface AckMsg { type: 'ack'; id: number; }
export interface ErrorMsg { type: 'error'; id?: number; message: string; }
export interface PongMsg { type: 'pong'; id?: number; }

export type ServerMessage = Welcome | StateMsg | ControlMsg | SceneMsg | Selection | ProposalsMsg |
  BeliefMsg | ExplanationMsg | FieldMsg | CloudMsg | ImageMsg | ProgressMsg | OutcomeMsg |
  StoppedMsg | LogMsg | StatsMsg | AckMsg | ErrorMsg | PongMsg;
export type ServerType = ServerMessage['type'];
export type MessageOf<T extends ServerType> = Extract<ServerMessage, { type: T }>;

/** One pilot command as in afford.pilot-script/1 (docs/FORMATS.md); `pose`
 *  carries the hand's absolute pose as `position` and `rotation` beside `hand`. */
export type PilotCommand =
  | { command: 'perceive' }
  | { command: 'select'; primitive: number }
  | { command: 'select'; point: Vec3 }
  | { command: 'oac'; name: string }
  | { command: 'proposal'; index: number }
  | { command: 'shift'; delta: Vec3; hand: number }
  | ({ command: 'pose'; hand: number } & Pose)
  | { command: 'base'; position?: Vec3; yaw?: number }
  | { command: 'execute'; parameters: Record<string, number>; force?: boolean };

export interface Crop { min: Vec3; max: Vec3; }
export type ClientMessage =
  | { type: 'hello'; role: 'pilot' | 'viewer'; bandwidth: 'low' | 'full' }
  | { type: 'take_control' } | { type: 'release_control' }
  | { type: 'command'; command: PilotCommand }
  | { type: 'pipeline'; source: 'camera' | 'file'; view: string; file?: string; crop?: Crop; preset: string; continuous: boolean }
  | { type: 'evaluate'; hand: number; pose: Pose }
  | { type: 'explain'; hand: number; pose?: Pose }
  | { type: 'field'; primitive: number; affordance: string }
  | { type: 'cloud'; stage: Stage }
  | { type: 'image' } | { type: 'undo' } | { type: 'stop' } | { type: 'ping' };

type Listener = (m: ServerMessage) => void;

/** The page's WebSocket: numbered requests, listeners by type, byte counts. */
export class PilotClient {
  bytesIn = 0;
  bytesOut = 0;
  messagesIn = 0;
  private ws: WebSocket | null = null;
  private nextId = 1;
  private listeners = new Map<string, Listener[]>();
  private recent: { t: number; n: number }[] = [];
  /** Called when the socket opens (the page sends `hello` then). */
  onOpen: () => void = () => {};

  constructor(readonly url: string) {}

  connect(): void {
    const ws = new WebSocket(this.url);
    this.ws = ws;
    ws.onopen = () => {
      this.emit({ type: 'log', time: new Date().toISOString(), line: `connected to ${this.url}` });
      this.onOpen();
    };
    ws.onclose = (e) => {
      this.emit({ type: 'log', time: new Date().toISOString(), line: `connection closed (${e.code}); reconnecting in 2 s` });
      setTimeout(() => this.connect(), 2000);
    };
    ws.onmessage = (e) => this.receive(String(e.data));
  }

  get open(): boolean { return this.ws !== null && this.ws.readyState === WebSocket.OPEN; }

  /** Sends a message with a fresh id; returns the id (0 when not connected). */
  send(message: ClientMessage): number {
    if (!this.open) return 0;
    const id = this.nextId++;
    const text = JSON.stringify({ ...message, id });
    this.bytesOut += text.length;
    this.ws!.send(text);
    return id;
  }

  on<T extends ServerType>(type: T, fn: (m: MessageOf<T>) => void): void {
    const list = this.listeners.get(type) ?? [];
    list.push(fn as Listener);
    this.listeners.set(type, list);
  }

  /** Bytes received in the last second (the page's own count). */
  bytesPerSecond(now = performance.now()): number {
    this.recent = this.recent.filter((r) => now - r.t < 1000);
    return this.recent.reduce((s, r) => s + r.n, 0);
  }

  private receive(text: string): void {
    const n = new TextEncoder().encode(text).length;
    this.bytesIn += n;
    this.messagesIn++;
    this.recent.push({ t: performance.now(), n });
    let m: ServerMessage;
    try {
      m = JSON.parse(text) as ServerMessage;
    } catch {
      return;
    }
    if (m && typeof m.type === 'string') this.emit(m);
  }

  private emit(m: ServerMessage): void {
    for (const fn of this.listeners.get(m.type) ?? []) fn(m);
    for (const fn of this.listeners.get('*') ?? []) fn(m);
  }
}

/** The WebSocket address beside the page, carrying the page's token if any. */
export function socketUrl(loc: Location): string {
  const proto = loc.protocol === 'https:' ? 'wss:' : 'ws:';
  const token = new URLSearchParams(loc.search).get('token');
  return `${proto}//${loc.host}/ws${token ? `?token=${encodeURIComponent(token)}` : ''}`;
}
