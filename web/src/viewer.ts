// The 3D viewport: one Viewer owns the renderer, scene, camera and controls
// (three.js OrbitControls for orbit/zoom/pan, TransformControls in rotate
// mode for the FK gizmo), the wooden mannequin loaded from the server's GLB
// (a skinned mesh with one bone per SMPL joint, driven here from the wasm
// pose), the IK handles, and the floor. It knows nothing of the pose maths:
// it reports drags and turns through ViewerCallbacks and shows the poses it
// is given. Renders on demand.
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { TransformControls } from "three/addons/controls/TransformControls.js";

import { HANDLES, JOINT_COUNT, JOINT_NAMES, JOINT_PARENTS } from "./body";
import { capturePointer } from "./sketch";
import type { Vec2, Vec3 } from "./state";

export type ViewName = "front" | "side" | "top";

/** A pose as the viewer shows it (all from the wasm model). */
export interface ViewerPose {
  /** 96: parent-relative quaternions [x, y, z, w] */
  local: Float64Array;
  /** 96: world joint-frame quaternions */
  world: Float64Array;
  /** 72: world joint positions, metres */
  positions: Float64Array;
  /** 72: rest offset of each joint from its parent */
  restOffsets: Float64Array;
  /** the pelvis, world */
  translation: Vec3;
}

export interface ViewerCallbacks {
  onHandleDragStart(joint: string): void;
  /** goal: where the pointer wants the joint, world metres */
  onHandleDrag(joint: string, goal: Vec3): void;
  onHandleDragEnd(joint: string, moved: boolean): void;
  onHandleDoubleClick(joint: string): void;
  /** a click on a body part (the joint it turns about), or on nothing */
  onSelect(joint: string | null): void;
  onRotateStart(joint: string): void;
  /** the gizmo's turn since the start: a world axis and an angle (radians) */
  onRotate(joint: string, axis: Vec3, angle: number): void;
  onRotateEnd(joint: string): void;
}

const HANDLE_RADIUS = 0.04;
const HANDLE_COLOURS = { free: 0xff8a00, pinned: 0x2f6fde, active: 0xffd21f };
const WOOD = 0xc69a6b;
const CLICK_SLOP = 6; // CSS pixels
const DOUBLE_CLICK_MS = 400;

interface HandleDrag {
  joint: string;
  pointerId: number;
  plane: THREE.Plane;
  offset: THREE.Vector3;
  startX: number;
  startY: number;
  moved: boolean;
  pending: { x: number; y: number } | null;
  frame: number;
}

export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  private readonly gizmo: TransformControls;
  private readonly gizmoHelper: THREE.Object3D;
  private readonly proxy = new THREE.Object3D();
  private readonly container: HTMLElement;
  private readonly callbacks: ViewerCallbacks;
  private mannequin: THREE.Object3D | null = null;
  private skinned: THREE.SkinnedMesh[] = [];
  private bones: (THREE.Bone | null)[] = new Array(JOINT_COUNT).fill(null);
  private readonly stick = new THREE.Group();
  private readonly stickParts: { bone: THREE.Mesh | null; ball: THREE.Mesh }[] = [];
  private readonly handles = new Map<string, THREE.Mesh>();
  private pins = new Set<string>();
  private pose: ViewerPose | null = null;
  private selected: string | null = null;
  private rotating = false;
  private rotateStart = new THREE.Quaternion();
  private gizmoUsed = false;
  private drag: HandleDrag | null = null;
  private click: { x: number; y: number; time: number; pointerId: number } | null = null;
  private lastHandleClick: { joint: string; time: number } | null = null;
  private hoverHandle: string | null = null;
  private view: ViewName = "front";
  private autoFrame = true;
  private frame = 0;
  private readonly resizeObserver: ResizeObserver;
  private readonly raycaster = new THREE.Raycaster();
  private readonly domListeners: [string, EventListener][] = [];

  constructor(container: HTMLElement, callbacks: ViewerCallbacks) {
    this.container = container;
    this.callbacks = callbacks;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.domElement.tabIndex = 0;
    container.prepend(this.renderer.domElement);

    this.camera = new THREE.PerspectiveCamera(35, 1, 0.05, 100);
    this.scene.background = new THREE.Color(0xe8eaee);
    this.buildStudio();

    // Listener order matters: ours first (handles win), then the gizmo, then the orbit.
    const dom = this.renderer.domElement;
    this.listen("pointerdown", (e) => this.onPointerDown(e as PointerEvent));
    this.listen("pointermove", (e) => this.onPointerMove(e as PointerEvent));
    this.listen("pointerup", (e) => this.onPointerUp(e as PointerEvent));
    this.listen("pointercancel", (e) => this.onPointerUp(e as PointerEvent));
    this.listen("contextmenu", (e) => e.preventDefault());

    this.gizmo = new TransformControls(this.camera, dom);
    this.gizmo.setMode("rotate");
    this.gizmo.setSpace("local");
    this.gizmo.setSize(0.85);
    this.gizmoHelper = this.gizmo.getHelper();
    this.scene.add(this.proxy);
    this.scene.add(this.gizmoHelper);
    this.gizmo.addEventListener("change", () => this.requestRender());
    this.gizmo.addEventListener("dragging-changed", (e) => {
      this.controls.enabled = !(e as unknown as { value: boolean }).value;
    });
    this.gizmo.addEventListener("mouseDown", () => {
      if (!this.selected) return;
      this.rotating = true;
      this.gizmoUsed = true;
      this.rotateStart.copy(this.proxy.quaternion);
      this.callbacks.onRotateStart(this.selected);
    });
    this.gizmo.addEventListener("objectChange", () => {
      if (!this.rotating || !this.selected) return;
      const delta = this.proxy.quaternion.clone().multiply(this.rotateStart.clone().invert()).normalize();
      if (delta.w < 0) delta.set(-delta.x, -delta.y, -delta.z, -delta.w);
      const angle = 2 * Math.acos(Math.min(1, delta.w));
      const s = Math.sqrt(Math.max(0, 1 - delta.w * delta.w));
      const axis: Vec3 = s > 1e-9 ? [delta.x / s, delta.y / s, delta.z / s] : [1, 0, 0];
      this.callbacks.onRotate(this.selected, axis, angle);
    });
    this.gizmo.addEventListener("mouseUp", () => {
      if (!this.rotating || !this.selected) return;
      this.rotating = false;
      this.callbacks.onRotateEnd(this.selected);
      this.syncProxy();
    });

    this.controls = new OrbitControls(this.camera, dom);
    this.controls.screenSpacePanning = true;
    this.controls.minDistance = 0.6;
    this.controls.maxDistance = 15;
    this.controls.addEventListener("change", () => this.requestRender());
    // Once the user orbits, zooms or pans, the camera stays where they put it.
    let orbiting = false;
    this.controls.addEventListener("start", () => (orbiting = true));
    this.controls.addEventListener("end", () => (orbiting = false));
    this.controls.addEventListener("change", () => {
      if (orbiting) this.autoFrame = false;
    });

    this.buildHandles();
    this.buildStick();
    this.setView("front");

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  // ---- scene ------------------------------------------------------------

  private buildStudio(): void {
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x9a9488, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(1.8, 4.2, 3.2);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    const s = sun.shadow.camera;
    s.left = -2;
    s.right = 2;
    s.top = 2.5;
    s.bottom = -1.5;
    s.near = 0.5;
    s.far = 12;
    sun.shadow.bias = -0.0005;
    this.scene.add(sun);
    const fill = new THREE.DirectionalLight(0xdfe8ff, 0.6);
    fill.position.set(-3, 2, -2);
    this.scene.add(fill);

    const floor = new THREE.Mesh(new THREE.PlaneGeometry(20, 20), new THREE.ShadowMaterial({ opacity: 0.16 }));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    floor.name = "floor";
    this.scene.add(floor);
    const grid = new THREE.GridHelper(8, 16, 0x9aa1ab, 0xc6cad1);
    grid.position.y = 0.0005;
    grid.name = "grid";
    this.scene.add(grid);
  }

  private buildHandles(): void {
    const geometry = new THREE.SphereGeometry(HANDLE_RADIUS, 20, 14);
    for (const { joint } of HANDLES) {
      const material = new THREE.MeshBasicMaterial({
        color: HANDLE_COLOURS.free,
        depthTest: false,
        transparent: true,
        opacity: 0.9,
      });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.renderOrder = 10;
      mesh.name = `handle:${joint}`;
      this.handles.set(joint, mesh);
      this.scene.add(mesh);
    }
  }

  /** A stand-in figure (wood cylinders and balls) until the mesh is loaded. */
  private buildStick(): void {
    const material = new THREE.MeshStandardMaterial({ color: WOOD, roughness: 0.6 });
    const cylinder = new THREE.CylinderGeometry(1, 1, 1, 12);
    cylinder.translate(0, 0.5, 0);
    const ball = new THREE.SphereGeometry(1, 14, 10);
    for (let j = 0; j < JOINT_COUNT; j++) {
      const b = new THREE.Mesh(ball, material);
      b.scale.setScalar(j === 15 ? 0.1 : 0.035);
      b.castShadow = true;
      this.stick.add(b);
      let bone: THREE.Mesh | null = null;
      if (JOINT_PARENTS[j] >= 0) {
        bone = new THREE.Mesh(cylinder, material);
        bone.castShadow = true;
        this.stick.add(bone);
      }
      this.stickParts.push({ bone, ball: b });
    }
    this.scene.add(this.stick);
  }

  /** Replaces the mannequin by the skinned mesh of a GLB (the server's export). */
  async setMesh(glb: ArrayBuffer): Promise<void> {
    const gltf = await new GLTFLoader().parseAsync(glb, "");
    const root = gltf.scene;
    const skinned: THREE.SkinnedMesh[] = [];
    root.traverse((o) => {
      if ((o as THREE.SkinnedMesh).isSkinnedMesh) {
        const mesh = o as THREE.SkinnedMesh;
        mesh.frustumCulled = false;
        mesh.castShadow = true;
        mesh.receiveShadow = true;
        skinned.push(mesh);
      }
    });
    if (skinned.length === 0) throw new Error("the mannequin GLB holds no skinned mesh");
    const bones: (THREE.Bone | null)[] = new Array(JOINT_COUNT).fill(null);
    for (const bone of skinned[0].skeleton.bones) {
      const j = (JOINT_NAMES as readonly string[]).indexOf(bone.name);
      if (j >= 0) bones[j] = bone;
    }
    if (bones.some((b) => b === null)) throw new Error("the mannequin GLB lacks some of the 24 joints");
    if (this.mannequin) {
      this.scene.remove(this.mannequin);
      disposeObject(this.mannequin);
    }
    this.mannequin = root;
    this.skinned = skinned;
    this.bones = bones;
    this.scene.add(root);
    this.stick.visible = false;
    if (this.pose) this.setPose(this.pose);
    this.requestRender();
  }

  get hasMesh(): boolean {
    return this.mannequin !== null;
  }

  // ---- pose -----------------------------------------------------------

  setPose(pose: ViewerPose): void {
    this.pose = pose;
    if (this.mannequin) {
      for (let j = 0; j < JOINT_COUNT; j++) {
        const bone = this.bones[j]!;
        bone.quaternion.set(pose.local[4 * j], pose.local[4 * j + 1], pose.local[4 * j + 2], pose.local[4 * j + 3]);
        if (j === 0) bone.position.set(...pose.translation);
        else bone.position.set(pose.restOffsets[3 * j], pose.restOffsets[3 * j + 1], pose.restOffsets[3 * j + 2]);
      }
    } else {
      this.updateStick(pose);
    }
    for (const [joint, mesh] of this.handles) {
      const j = JOINT_NAMES.indexOf(joint as (typeof JOINT_NAMES)[number]);
      mesh.position.set(pose.positions[3 * j], pose.positions[3 * j + 1], pose.positions[3 * j + 2]);
    }
    if (!this.rotating) this.syncProxy();
    this.requestRender();
  }

  private updateStick(pose: ViewerPose): void {
    const p = (j: number) =>
      new THREE.Vector3(pose.positions[3 * j], pose.positions[3 * j + 1], pose.positions[3 * j + 2]);
    const up = new THREE.Vector3(0, 1, 0);
    for (let j = 0; j < JOINT_COUNT; j++) {
      const { bone, ball } = this.stickParts[j];
      const at = p(j);
      ball.position.copy(at);
      if (j === 15) ball.position.y += 0.09;
      if (bone) {
        const from = p(JOINT_PARENTS[j]);
        const d = at.clone().sub(from);
        bone.position.copy(from);
        bone.quaternion.setFromUnitVectors(up, d.clone().normalize());
        const r = j >= 16 || j === 12 || j === 13 || j === 14 ? 0.025 : 0.04;
        bone.scale.set(r, Math.max(1e-4, d.length()), r);
      }
    }
  }

  /**
   * The lowest point of the mannequin (the skinned mesh; joints minus a
   * margin without it) for the pose last shown, metres.
   */
  lowestPoint(): number | null {
    if (!this.pose) return null;
    if (!this.mannequin) {
      let min = Infinity;
      for (let j = 0; j < JOINT_COUNT; j++) min = Math.min(min, this.pose.positions[3 * j + 1]);
      return min - 0.035;
    }
    this.mannequin.updateMatrixWorld(true);
    const v = new THREE.Vector3();
    let min = Infinity;
    const seen = new Set<THREE.BufferAttribute | THREE.InterleavedBufferAttribute>();
    for (const mesh of this.skinned) {
      const position = mesh.geometry.getAttribute("position");
      if (seen.has(position)) continue;
      seen.add(position);
      for (let i = 0; i < position.count; i++) {
        mesh.getVertexPosition(i, v);
        v.applyMatrix4(mesh.matrixWorld);
        if (v.y < min) min = v.y;
      }
    }
    return min;
  }

  // ---- handles, pins, selection ---------------------------------------

  setPins(pins: Iterable<string>): void {
    this.pins = new Set(pins);
    this.updateHandleColours();
  }

  private updateHandleColours(): void {
    for (const [joint, mesh] of this.handles) {
      const material = mesh.material as THREE.MeshBasicMaterial;
      const active = this.drag?.joint === joint || this.hoverHandle === joint;
      material.color.setHex(
        active ? HANDLE_COLOURS.active : this.pins.has(joint) ? HANDLE_COLOURS.pinned : HANDLE_COLOURS.free,
      );
      mesh.scale.setScalar(active ? 1.25 : 1);
    }
    this.requestRender();
  }

  /** Shows the rotation gizmo on `joint` (null hides it). */
  select(joint: string | null): void {
    this.selected = joint;
    if (joint) {
      this.syncProxy();
      this.gizmo.attach(this.proxy);
    } else {
      this.gizmo.detach();
    }
    this.requestRender();
  }

  get selectedJoint(): string | null {
    return this.selected;
  }

  /** The gizmo ring under the pointer ("X", "Y", "Z", "E", "XYZE") or null. */
  get gizmoAxis(): string | null {
    return this.selected ? this.gizmo.axis : null;
  }

  private syncProxy(): void {
    if (!this.selected || !this.pose) return;
    const j = JOINT_NAMES.indexOf(this.selected as (typeof JOINT_NAMES)[number]);
    const p = this.pose;
    this.proxy.position.set(p.positions[3 * j], p.positions[3 * j + 1], p.positions[3 * j + 2]);
    this.proxy.quaternion.set(p.world[4 * j], p.world[4 * j + 1], p.world[4 * j + 2], p.world[4 * j + 3]);
    this.proxy.updateMatrixWorld();
  }

  /** Client (page) coordinates of a world point. */
  toClient(world: Vec3): Vec2 {
    const v = new THREE.Vector3(...world).project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
  }

  handleClient(joint: string): Vec2 | null {
    const mesh = this.handles.get(joint);
    return mesh ? this.toClient([mesh.position.x, mesh.position.y, mesh.position.z]) : null;
  }

  private pickHandle(clientX: number, clientY: number, pointerType: string): string | null {
    const reach = pointerType === "touch" ? 28 : pointerType === "pen" ? 20 : 16;
    let best: string | null = null;
    let bestD = Infinity;
    for (const [joint, mesh] of this.handles) {
      if (!mesh.visible) continue;
      const [x, y] = this.toClient([mesh.position.x, mesh.position.y, mesh.position.z]);
      const d = Math.hypot(x - clientX, y - clientY);
      if (d < reach && d < bestD) {
        best = joint;
        bestD = d;
      }
    }
    return best;
  }

  /** The joint whose body part is under the pointer (the joint it turns about). */
  pickBodyPart(clientX: number, clientY: number): string | null {
    if (!this.mannequin) return this.pickStick(clientX, clientY);
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    this.mannequin.updateMatrixWorld(true);
    for (const mesh of this.skinned) mesh.computeBoundingSphere();
    const hits = this.raycaster.intersectObjects(this.skinned, false);
    const hit = hits[0];
    if (!hit || !hit.face) return null;
    const mesh = hit.object as THREE.SkinnedMesh;
    const skinIndex = mesh.geometry.getAttribute("skinIndex");
    const bone = mesh.skeleton.bones[skinIndex.getX(hit.face.a)];
    return bone && (JOINT_NAMES as readonly string[]).includes(bone.name) ? bone.name : null;
  }

  private pickStick(clientX: number, clientY: number): string | null {
    if (!this.pose) return null;
    let best: string | null = null;
    let bestD = 14;
    for (let j = 1; j < JOINT_COUNT; j++) {
      const parent = JOINT_PARENTS[j];
      const a = this.toClient([
        this.pose.positions[3 * parent],
        this.pose.positions[3 * parent + 1],
        this.pose.positions[3 * parent + 2],
      ]);
      const b = this.toClient([
        this.pose.positions[3 * j],
        this.pose.positions[3 * j + 1],
        this.pose.positions[3 * j + 2],
      ]);
      const dx = b[0] - a[0];
      const dy = b[1] - a[1];
      const t = Math.max(0, Math.min(1, ((clientX - a[0]) * dx + (clientY - a[1]) * dy) / (dx * dx + dy * dy || 1)));
      const d = Math.hypot(clientX - a[0] - t * dx, clientY - a[1] - t * dy);
      if (d < bestD) {
        bestD = d;
        best = JOINT_NAMES[parent];
      }
    }
    return best;
  }

  // ---- pointer --------------------------------------------------------

  private listen(type: string, listener: EventListener): void {
    this.renderer.domElement.addEventListener(type, listener);
    this.domListeners.push([type, listener]);
  }

  private onPointerDown(e: PointerEvent): void {
    this.gizmoUsed = false;
    if (this.drag) return;
    if (e.pointerType === "mouse" && e.button !== 0) return;
    // A hovered gizmo ring takes the press (mouse and pen hover; touch does not).
    if (this.selected && this.gizmo.axis !== null && e.pointerType !== "touch") return;
    const joint = this.pickHandle(e.clientX, e.clientY, e.pointerType);
    if (!joint) {
      this.click = { x: e.clientX, y: e.clientY, time: e.timeStamp, pointerId: e.pointerId };
      return;
    }
    // The handle takes the press: neither the gizmo nor the orbit sees it.
    e.stopImmediatePropagation();
    e.preventDefault();
    capturePointer(this.renderer.domElement, e.pointerId);
    const mesh = this.handles.get(joint)!;
    const normal = new THREE.Vector3();
    this.camera.getWorldDirection(normal);
    const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, mesh.position);
    const hit = this.rayToPlane(e.clientX, e.clientY, plane) ?? mesh.position.clone();
    this.drag = {
      joint,
      pointerId: e.pointerId,
      plane,
      offset: mesh.position.clone().sub(hit),
      startX: e.clientX,
      startY: e.clientY,
      moved: false,
      pending: null,
      frame: 0,
    };
    this.controls.enabled = false;
    this.updateHandleColours();
    this.callbacks.onHandleDragStart(joint);
  }

  private onPointerMove(e: PointerEvent): void {
    const drag = this.drag;
    if (drag && e.pointerId === drag.pointerId) {
      e.stopImmediatePropagation();
      if (!drag.moved && Math.hypot(e.clientX - drag.startX, e.clientY - drag.startY) < 2) return;
      drag.moved = true;
      drag.pending = { x: e.clientX, y: e.clientY };
      if (!drag.frame) drag.frame = requestAnimationFrame(() => this.flushDrag());
      return;
    }
    if (e.pointerType !== "touch" && !this.rotating) {
      const hover = this.pickHandle(e.clientX, e.clientY, e.pointerType);
      if (hover !== this.hoverHandle) {
        this.hoverHandle = hover;
        this.renderer.domElement.style.cursor = hover ? "grab" : "";
        this.updateHandleColours();
      }
    }
  }

  private flushDrag(): void {
    const drag = this.drag;
    if (!drag) return;
    if (drag.frame) cancelAnimationFrame(drag.frame);
    drag.frame = 0;
    if (!drag.pending) return;
    const hit = this.rayToPlane(drag.pending.x, drag.pending.y, drag.plane);
    drag.pending = null;
    if (!hit) return;
    hit.add(drag.offset);
    this.callbacks.onHandleDrag(drag.joint, [hit.x, hit.y, hit.z]);
  }

  private onPointerUp(e: PointerEvent): void {
    const drag = this.drag;
    if (drag && e.pointerId === drag.pointerId) {
      e.stopImmediatePropagation();
      this.flushDrag();
      this.drag = null;
      this.controls.enabled = true;
      this.updateHandleColours();
      this.callbacks.onHandleDragEnd(drag.joint, drag.moved);
      if (!drag.moved) {
        const last = this.lastHandleClick;
        if (last && last.joint === drag.joint && e.timeStamp - last.time < DOUBLE_CLICK_MS) {
          this.lastHandleClick = null;
          this.callbacks.onHandleDoubleClick(drag.joint);
        } else {
          this.lastHandleClick = { joint: drag.joint, time: e.timeStamp };
        }
      }
      return;
    }
    const click = this.click;
    this.click = null;
    const used = this.gizmoUsed || this.rotating;
    this.gizmoUsed = false;
    if (!click || click.pointerId !== e.pointerId || used) return;
    if (Math.hypot(e.clientX - click.x, e.clientY - click.y) > CLICK_SLOP || e.timeStamp - click.time > 700) return;
    this.callbacks.onSelect(this.pickBodyPart(e.clientX, e.clientY));
  }

  private rayToPlane(clientX: number, clientY: number, plane: THREE.Plane): THREE.Vector3 | null {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    return this.raycaster.ray.intersectPlane(plane, new THREE.Vector3());
  }

  get dragging(): boolean {
    return this.drag !== null || this.rotating;
  }

  // ---- camera ---------------------------------------------------------

  /**
   * Front (the sketch's view), side (from the figure's left) or top, framing
   * the figure (at least a standing person's height, so the scale stays put
   * for ordinary poses). Until the user orbits, refit() keeps it framed.
   */
  setView(view: ViewName): void {
    this.view = view;
    this.autoFrame = true;
    const box = this.figureBox();
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const vfov = THREE.MathUtils.degToRad(this.camera.fov);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    let halfW: number;
    let halfH: number;
    let depth: number;
    let direction: THREE.Vector3;
    if (view === "top") {
      halfW = size.x / 2;
      halfH = size.z / 2;
      depth = size.y / 2;
      direction = new THREE.Vector3(0, 1, 0.002);
    } else {
      halfW = (view === "front" ? size.x : size.z) / 2;
      halfH = size.y / 2;
      depth = (view === "front" ? size.z : size.x) / 2;
      direction = view === "front" ? new THREE.Vector3(0, 0.06, 1) : new THREE.Vector3(1, 0.06, 0);
    }
    const margin = 1.1;
    const distance = margin * Math.max(halfH / Math.tan(vfov / 2), halfW / Math.tan(hfov / 2)) + depth;
    this.camera.position.copy(centre).addScaledVector(direction.normalize(), distance);
    this.controls.target.copy(centre);
    this.camera.lookAt(centre);
    this.controls.update();
    this.requestRender();
  }

  /** Frames the figure again in the current view, unless the user has moved the camera since. */
  refit(): void {
    if (this.autoFrame) this.setView(this.view);
  }

  /** The figure's extent (joints padded by the body around them), at least a standing person's. */
  private figureBox(): THREE.Box3 {
    const box = new THREE.Box3();
    const p = this.pose?.positions;
    if (!p) return new THREE.Box3(new THREE.Vector3(-0.95, 0, -0.3), new THREE.Vector3(0.95, 1.9, 0.3));
    const v = new THREE.Vector3();
    for (let j = 0; j < JOINT_COUNT; j++) {
      const pad = j === 15 ? 0.22 : j >= 20 ? 0.11 : 0.07;
      v.set(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
      box.expandByPoint(v.clone().addScalar(pad));
      box.expandByPoint(v.clone().addScalar(-pad));
    }
    box.min.y = Math.min(box.min.y, 0);
    const centre = box.getCenter(new THREE.Vector3());
    const grow = (lo: "x" | "y" | "z", min: number) => {
      const size = box.max[lo] - box.min[lo];
      if (size >= min) return;
      if (lo === "y") box.max.y = box.min.y + min;
      else {
        box.min[lo] = centre[lo] - min / 2;
        box.max[lo] = centre[lo] + min / 2;
      }
    };
    grow("y", 1.9);
    grow("x", 1.0);
    grow("z", 1.0);
    return box;
  }

  // ---- rendering ------------------------------------------------------

  requestRender(): void {
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.render();
    });
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }

  resize(): void {
    const r = this.container.getBoundingClientRect();
    const w = Math.max(1, Math.floor(r.width));
    const h = Math.max(1, Math.floor(r.height));
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  /** A PNG of the view without the handles and the gizmo. */
  async screenshot(): Promise<Blob> {
    const handlesVisible = [...this.handles.values()].map((m) => m.visible);
    for (const m of this.handles.values()) m.visible = false;
    const gizmoVisible = this.gizmoHelper.visible;
    this.gizmoHelper.visible = false;
    this.render();
    const blob = await new Promise<Blob | null>((resolve) => this.renderer.domElement.toBlob(resolve, "image/png"));
    [...this.handles.values()].forEach((m, i) => (m.visible = handlesVisible[i]));
    this.gizmoHelper.visible = gizmoVisible;
    this.render();
    if (!blob) throw new Error("the browser could not make a PNG of the view");
    return blob;
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    cancelAnimationFrame(this.frame);
    for (const [type, listener] of this.domListeners) this.renderer.domElement.removeEventListener(type, listener);
    this.gizmo.dispose();
    this.controls.dispose();
    disposeObject(this.scene);
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }
}

function disposeObject(root: THREE.Object3D): void {
  root.traverse((o) => {
    const mesh = o as THREE.Mesh;
    if (mesh.geometry) mesh.geometry.dispose();
    const material = mesh.material as THREE.Material | THREE.Material[] | undefined;
    if (Array.isArray(material)) material.forEach((m) => m.dispose());
    else material?.dispose();
  });
}
