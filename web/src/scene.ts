// scene.ts — the 3D view (widget C): three.js renderer, orbit camera, the
// primitives of the latest `scene` drawn as shapes, the robot's base and
// hands, stage clouds, the selected affordance's belief field, the chosen
// poses as hand glyphs with a 6-DoF gizmo, and picking by raycast.
// World frame W: z up, metres; rotations arrive as (w, x, y, z).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import { beliefColour, decodeCloud, decodeField, labelColour } from './decode';
import type { CloudMsg, FieldMsg, Pose, Primitive, Quat, Vec3 } from './protocol';

const TYPE_COLOURS: Record<string, number> = { plane: 0x5b8fd6, cylinder: 0xd69a5b, sphere: 0x9b6bd6, box: 0x6bb38a };

export function toQuaternion(q: Quat): THREE.Quaternion { return new THREE.Quaternion(q[1], q[2], q[3], q[0]); }
export function fromObject(o: THREE.Object3D): Pose {
  const p = o.position, q = o.quaternion;
  return { position: [p.x, p.y, p.z], rotation: [q.w, q.x, q.y, q.z] };
}
function setPose(o: THREE.Object3D, pose: Pose): void {
  o.position.set(...pose.position);
  o.quaternion.copy(toQuaternion(pose.rotation));
}
const v3 = (a: Vec3) => new THREE.Vector3(a[0], a[1], a[2]);

/** A plane primitive's polygon, triangulated in its own plane. */
function planeGeometry(polygon: Vec3[], normal: Vec3): THREE.BufferGeometry {
  const n = v3(normal).normalize();
  const u = new THREE.Vector3().subVectors(v3(polygon[1]), v3(polygon[0])).normalize();
  const w = new THREE.Vector3().crossVectors(n, u);
  const flat = polygon.map((p) => new THREE.Vector2(v3(p).dot(u), v3(p).dot(w)));
  const faces = THREE.ShapeUtils.triangulateShape(flat, []);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(polygon.flat(), 3));
  g.setIndex(faces.flat());
  g.computeVertexNormals();
  return g;
}

/** The mesh of one primitive: its shape where given, else its oriented box. */
function primitiveObject(p: Primitive): THREE.Object3D {
  const s = p.shape ?? {};
  const mat = new THREE.MeshStandardMaterial({
    color: TYPE_COLOURS[p.type] ?? 0x999999, transparent: true, opacity: 0.8, side: THREE.DoubleSide, roughness: 0.7,
  });
  let mesh: THREE.Mesh;
  if (p.type === 'plane' && s.polygon && s.polygon.length >= 3 && s.normal) {
    mesh = new THREE.Mesh(planeGeometry(s.polygon, s.normal), mat);
  } else if (p.type === 'cylinder' && s.axis && s.radius) {
    const len = s.length ?? s.height ?? 2 * Math.max(...p.box.half);
    mesh = new THREE.Mesh(new THREE.CylinderGeometry(s.radius, s.radius, len, 32), mat);
    mesh.position.copy(v3(s.point ?? s.center ?? p.box.center));
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), v3(s.axis).normalize());
  } else if (p.type === 'sphere' && s.radius) {
    mesh = new THREE.Mesh(new THREE.SphereGeometry(s.radius, 32, 16), mat);
    mesh.position.copy(v3(s.center ?? p.box.center));
  } else {
    const axes = s.axes ?? p.box.axes, half = s.half ?? p.box.half;
    mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * half[0], 2 * half[1], 2 * half[2]), mat);
    mesh.position.copy(v3(s.center ?? p.box.center));
    mesh.quaternion.setFromRotationMatrix(new THREE.Matrix4().makeBasis(v3(axes[0]), v3(axes[1]), v3(axes[2])));
  }
  mesh.userData.primitiveId = p.id;
  const edges = new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry, 30),
    new THREE.LineBasicMaterial({ color: 0x1a1d22 }));
  mesh.add(edges);
  return mesh;
}

/** A hand: palm plate behind the contact, two fingers towards +z (the grasp
 *  direction, into the primitive), y along the palm (SPEC §3). */
function handGlyph(colour: number, opacity: number): THREE.Group {
  const g = new THREE.Group();
  const mat = new THREE.MeshStandardMaterial({ color: colour, transparent: opacity < 1, opacity });
  const palm = new THREE.Mesh(new THREE.BoxGeometry(0.08, 0.1, 0.02), mat);
  palm.position.z = -0.045;
  g.add(palm);
  for (const x of [-0.036, 0.036]) {
    const finger = new THREE.Mesh(new THREE.BoxGeometry(0.012, 0.09, 0.04), mat);
    finger.position.set(x, 0, -0.018);
    g.add(finger);
  }
  g.add(new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(0, 0, -0.14), 0.12, colour, 0.03, 0.02));
  return g;
}

function pointsObject(positions: Float32Array, colours: Float32Array, size: number): THREE.Points {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  g.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  return new THREE.Points(g, new THREE.PointsMaterial({ size, vertexColors: true, sizeAttenuation: true }));
}

function clear(group: THREE.Group): void {
  for (const c of [...group.children]) {
    group.remove(c);
    c.traverse((o) => {
      const m = o as THREE.Mesh;
      m.geometry?.dispose();
      const mats = Array.isArray(m.material) ? m.material : m.material ? [m.material] : [];
      mats.forEach((x) => x.dispose());
    });
  }
}

export interface GizmoEvents {
  start(hand: number): void;
  move(hand: number, pose: Pose): void;
  end(hand: number, pose: Pose): void;
}

export class SceneView {
  readonly renderer: THREE.WebGLRenderer;
  readonly camera = new THREE.PerspectiveCamera(50, 1, 0.02, 100);
  private scene = new THREE.Scene();
  private orbit: OrbitControls;
  private gizmo: TransformControls;
  private primitives = new THREE.Group();
  private robot = new THREE.Group();
  private hands = new THREE.Group();
  private ghosts = new THREE.Group();
  private clouds = new Map<string, THREE.Points>();
  private field: THREE.Points | null = null;
  private selected: number | null = null;
  private gizmoHand = -1;
  private framed = false;
  private pending = false;
  onPick: (primitive: number | null, point: Vec3 | null) => void = () => {};
  gizmoEvents: GizmoEvents = { start() {}, move() {}, end() {} };

  constructor(readonly container: HTMLElement) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio));
    this.renderer.domElement.dataset.testid = 'view-canvas';
    container.appendChild(this.renderer.domElement);
    this.scene.background = new THREE.Color(0x15181d);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-1.5, -2.5, 2.2);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(8, 16, 0x3a4050, 0x262b33);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid, new THREE.AxesHelper(0.3), this.primitives, this.robot, this.hands, this.ghosts);
    this.orbit = new OrbitControls(this.camera, this.renderer.domElement);
    this.orbit.target.set(1, 0, 0.8);
    this.orbit.addEventListener('change', () => this.render());
    this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
    this.gizmo.setSize(0.8);
    this.scene.add(this.gizmo.getHelper());
    this.wireGizmo();
    this.wirePicking();
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  /** Draws on the next animation frame (the view renders on demand). */
  render(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.orbit.update();
      this.renderer.render(this.scene, this.camera);
    });
  }

  setPrimitives(list: Primitive[]): void {
    clear(this.primitives);
    for (const p of list) this.primitives.add(primitiveObject(p));
    this.highlight(this.selected);
    if (!this.framed && list.length > 0) this.frame();
    this.render();
  }

  /** Points the camera at the primitives' bounding sphere. */
  frame(): void {
    const box = new THREE.Box3().setFromObject(this.primitives);
    if (box.isEmpty()) return;
    const s = box.getBoundingSphere(new THREE.Sphere());
    this.orbit.target.copy(s.center);
    const dir = new THREE.Vector3(-0.9, -1.1, 0.9).normalize();
    this.camera.position.copy(s.center).addScaledVector(dir, Math.max(1, s.radius * 1.9));
    this.framed = true;
    this.render();
  }

  /** Turns the camera to a primitive, keeping the direction it looks from. */
  focus(id: number): void {
    const o = this.primitives.children.find((c) => c.userData.primitiveId === id);
    if (!o) return;
    const s = new THREE.Box3().setFromObject(o).getBoundingSphere(new THREE.Sphere());
    const dir = this.camera.position.clone().sub(this.orbit.target).normalize();
    this.orbit.target.copy(s.center);
    this.camera.position.copy(s.center).addScaledVector(dir, Math.max(1.2, 3 * s.radius));
    this.render();
  }

  highlight(id: number | null): void {
    this.selected = id;
    for (const o of this.primitives.children) {
      const m = (o as THREE.Mesh).material as THREE.MeshStandardMaterial;
      const on = o.userData.primitiveId === id;
      m.emissive.setHex(on ? 0x665500 : 0x000000);
      m.opacity = id === null || on ? 0.85 : 0.45;
    }
    this.render();
  }

  setRobot(base: Pose | null, hands: Pose[]): void {
    clear(this.robot);
    if (base) {
      const g = new THREE.Group();
      const disc = new THREE.Mesh(new THREE.CylinderGeometry(0.3, 0.3, 0.04, 32),
        new THREE.MeshStandardMaterial({ color: 0x8a8f99 }));
      disc.rotation.x = Math.PI / 2;
      g.add(disc, new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 0.03), 0.5, 0xe0e0e0));
      setPose(g, base);
      this.robot.add(g);
    }
    for (const h of hands) {
      const g = handGlyph(0x9aa3ad, 1);
      setPose(g, h);
      this.robot.add(g);
    }
    this.render();
  }

  /** The chosen poses (with gizmo on `active`) and the proposal's poses. */
  setPoses(current: Pose[], proposed: Pose[], active: number): void {
    if (this.gizmo.dragging) return;
    this.gizmo.detach();
    clear(this.hands);
    clear(this.ghosts);
    proposed.forEach((p) => { const g = handGlyph(0x39c5bb, 0.3); setPose(g, p); this.ghosts.add(g); });
    current.forEach((p, i) => {
      const g = handGlyph(i === 0 ? 0x39d0ff : 0xff7bd0, 1);
      setPose(g, p);
      g.userData.hand = i;
      this.hands.add(g);
    });
    this.gizmoHand = active < current.length ? active : -1;
    if (this.gizmoHand >= 0) this.gizmo.attach(this.hands.children[this.gizmoHand]);
    this.render();
  }

  setGizmoMode(mode: 'translate' | 'rotate'): void { this.gizmo.setMode(mode); this.render(); }

  setField(m: FieldMsg | null): void {
    if (this.field) { this.scene.remove(this.field); this.field.geometry.dispose(); this.field = null; }
    if (m && m.contacts > 0) {
      const { positions, values } = decodeField(m);
      const colours = new Float32Array(values.length * 3);
      values.forEach((v, i) => colours.set(beliefColour(v / 255), 3 * i));
      this.field = pointsObject(positions.subarray(0, 3 * values.length), colours, 0.018);
      this.scene.add(this.field);
    }
    this.render();
  }

  fieldPoints(): number { return this.field ? this.field.geometry.getAttribute('position').count : 0; }

  setCloud(m: CloudMsg, colour: string): void {
    this.removeCloud(m.stage);
    const { points, labels } = decodeCloud(m);
    const c = new THREE.Color(colour);
    const colours = new Float32Array(points.length);
    for (let i = 0; i < m.count; i++) {
      const rgb: Vec3 = labels && labels[i] >= 0 ? labelColour(labels[i]) : [c.r, c.g, c.b];
      colours.set(rgb, 3 * i);
    }
    const obj = pointsObject(points, colours, 0.008);
    this.clouds.set(m.stage, obj);
    this.scene.add(obj);
    this.render();
  }

  removeCloud(stage: string): void {
    const o = this.clouds.get(stage);
    if (o) { this.scene.remove(o); o.geometry.dispose(); this.clouds.delete(stage); this.render(); }
  }

  cloudStages(): string[] { return [...this.clouds.keys()]; }

  /** Page coordinates of a primitive's centre (for tests and the log). */
  screenOf(id: number): { x: number; y: number } | null {
    const o = this.primitives.children.find((c) => c.userData.primitiveId === id);
    if (!o) return null;
    const c = new THREE.Box3().setFromObject(o).getCenter(new THREE.Vector3());
    return this.toPage(c);
  }

  /** Page coordinates of a world point (for tests: a click where an object is). */
  screenOfPoint(p: Vec3): { x: number; y: number } {
    return this.toPage(v3(p));
  }

  /** Page coordinates of the gizmo's centre and of a point `d` m along world x from it. */
  gizmoScreen(d = 0.1): { center: { x: number; y: number }; xAxis: { x: number; y: number } } | null {
    const o = this.gizmoHand >= 0 ? this.hands.children[this.gizmoHand] : null;
    if (!o) return null;
    return { center: this.toPage(o.position), xAxis: this.toPage(o.position.clone().add(new THREE.Vector3(d, 0, 0))) };
  }

  /** Moves the gizmo's hand by (dx, dy, dz) in `steps` steps, firing the same
   *  events a drag does (start, move per step, end). */
  async nudge(delta: Vec3, steps = 5, stepMs = 60): Promise<Pose | null> {
    const o = this.gizmoHand >= 0 ? this.hands.children[this.gizmoHand] : null;
    if (!o) return null;
    const hand = this.gizmoHand;
    this.gizmoEvents.start(hand);
    for (let i = 0; i < steps; i++) {
      o.position.add(v3(delta).multiplyScalar(1 / steps));
      this.gizmoEvents.move(hand, fromObject(o));
      this.render();
      await new Promise((r) => setTimeout(r, stepMs));
    }
    const pose = fromObject(o);
    this.gizmoEvents.end(hand, pose);
    return pose;
  }

  private toPage(p: THREE.Vector3): { x: number; y: number } {
    const ndc = p.clone().project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + (ndc.x + 1) / 2 * r.width, y: r.top + (1 - ndc.y) / 2 * r.height };
  }

  private wireGizmo(): void {
    this.gizmo.addEventListener('change', () => this.render());
    this.gizmo.addEventListener('dragging-changed', (e) => {
      this.orbit.enabled = !e.value;
      const o = this.gizmo.object;
      if (!o) return;
      if (e.value) this.gizmoEvents.start(this.gizmoHand);
      else this.gizmoEvents.end(this.gizmoHand, fromObject(o));
    });
    this.gizmo.addEventListener('objectChange', () => {
      if (this.gizmo.object) this.gizmoEvents.move(this.gizmoHand, fromObject(this.gizmo.object));
    });
  }

  /** A click (press and release within 5 px, not on the gizmo) picks a primitive. */
  private wirePicking(): void {
    const el = this.renderer.domElement;
    let down: { x: number; y: number } | null = null;
    el.addEventListener('pointerdown', (e) => { down = this.gizmo.axis ? null : { x: e.clientX, y: e.clientY }; });
    el.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down.x, e.clientY - down.y) > 5) return;
      const r = el.getBoundingClientRect();
      const ndc = new THREE.Vector2((e.clientX - r.left) / r.width * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
      const ray = new THREE.Raycaster();
      ray.setFromCamera(ndc, this.camera);
      const hit = ray.intersectObjects(this.primitives.children, false)[0];
      this.onPick(hit ? hit.object.userData.primitiveId as number : null,
        hit ? [hit.point.x, hit.point.y, hit.point.z] : null);
    });
  }

  private resize(): void {
    const w = Math.max(1, this.container.clientWidth), h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }
}
