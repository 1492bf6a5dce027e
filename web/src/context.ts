// context.ts — what the widgets share: the connection, the 3D view and the
// latest state the server sent.
import type { PilotClient, Pose, ProposalsMsg, SceneMsg, Selection, Welcome } from './protocol';
import type { SceneView } from './scene';

export interface AppState {
  welcome: Welcome | null;
  control: number | null;
  scene: SceneMsg | null;
  selection: Selection | null;
  proposals: ProposalsMsg | null;
  /** The affordance whose field is shown: primitive id and node. */
  field: { primitive: number; affordance: string } | null;
  /** The hand the gizmo is on (0, or 1 for a pose pair). */
  hand: number;
  running: string | null;
  base: Pose | null;
  hands: Pose[];
}

export interface Context {
  client: PilotClient;
  view: SceneView;
  state: AppState;
  /** A line in the event log (widget E). */
  log(line: string): void;
  /** Subscribers to local changes (the selection, the field, the hand). */
  changed(what: 'welcome' | 'selection' | 'field' | 'hand' | 'scene' | 'control'): void;
  listen(fn: (what: string) => void): void;
}

/** This page's client is the pilot in control (what NeedsControl on the server asks). */
export function inControl(state: AppState): boolean {
  const me = state.welcome?.client;
  return me !== undefined && state.control === me;
}

export function newState(): AppState {
  return { welcome: null, control: null, scene: null, selection: null, proposals: null, field: null, hand: 0,
    running: null, base: null, hands: [] };
}
