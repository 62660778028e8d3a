// SPDX-License-Identifier: MIT
// The 3D view: one bone per segment from its origin (proximal joint) to its distal end, both from the
// daemon's forward kinematics in the skeleton frame (z up, metres), with the segment's axes at its origin
// and a colour for its sensor's state. Every actor of the daemon where the skeleton frame puts it; with
// several, each actor's joints in its own colour. Under each actor the path its root walked, on a floor grid
// that goes along with the first actor, which the camera follows too.
// No import map (mocap-web's Content-Security-Policy allows no inline script): the served copies by path.
import * as THREE from './vendor/three/three.module.js';
import { OrbitControls } from './vendor/three/addons/controls/OrbitControls.js';

const COLOURS = {
  ok: 0x5ec16a,
  initialising: 0x9aa4ae,
  stale: 0xff4d4d,
  rejecting: 0xffa726,
};
const Y_AXIS = new THREE.Vector3(0, 1, 0);
// Actors whose roots are this close when first seen stand in one another (each daemon actor's root has
// its own offset in its configuration, often the same): the later one is drawn a multiple of
// ACTOR_SPACING_M to the side, the first free place.
const OVERLAP_M = 0.5;
const ACTOR_SPACING_M = 1.0;
// The floor grid: 1 m cells over a square of FLOOR_SIZE_M, centred on the followed actor at the nearest
// grid line (so the lines stay put in the room and the actor is never nearer its edge than 9.5 m).
const FLOOR_SIZE_M = 20;
const FLOOR_CELL_M = 1;
// The path walked: a point per PATH_SPACING_M at least (a standing actor adds none, only moves the last one,
// which is always where the root is now), the last PATH_POINTS of them (100 m at least, minutes of walking).
// A root that moves more than PATH_JUMP_M between two frames, and more than a run (PATH_SPEED_M_S) takes it
// in the sensor time between them (up to PATH_GAP_S of it), was put back (reset position, a restarted
// mocapd): its path starts again there. A walk whose frames came late (a busy machine) goes on.
const PATH_SPACING_M = 0.02;
const PATH_POINTS = 5000;
const PATH_JUMP_M = 1.0;
const PATH_SPEED_M_S = 4.0;
const PATH_GAP_S = 1.0;
const PATH_LIFT_M = 0.005; // above the grid's lines, which would hide it at z = 0
const PATH_COLOUR = 0x4aa3ff;

/**
 * The floor's lines, `cells` × `cells` cells of `cell` m about the origin in the x-y plane, each line in
 * pieces of one cell: a line running past the camera (one end behind it) was not drawn at all by
 * Chromium's software WebGL (SwiftShader), three's GridHelper with it.
 */
function floorGrid(cells, cell, colour) {
  const half = (cells * cell) / 2;
  const points = [];
  for (let i = 0; i <= cells; i++) {
    const across = -half + i * cell;
    for (let j = 0; j < cells; j++) {
      const along = -half + j * cell;
      points.push(across, along, 0, across, along + cell, 0); // along y
      points.push(along, across, 0, along + cell, across, 0); // along x
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(points, 3));
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour }));
}

export class SkeletonScene {
  /** Throws when the browser has no WebGL. */
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15181d);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    this.camera.up.set(0, 0, 1); // the skeleton frame is z up
    this.camera.position.set(3.2, 1.6, 1.7);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.9);
    this.controls.enableDamping = true;
    this.controls.update();

    this.grid = floorGrid(FLOOR_SIZE_M / FLOOR_CELL_M, FLOOR_CELL_M, 0x3a424d);
    this.scene.add(this.grid);
    this.scene.add(new THREE.AxesHelper(0.3)); // the skeleton frame at the origin
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303030, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);

    this.boneGeometry = new THREE.CylinderGeometry(0.018, 0.018, 1, 12); // along y, height 1: scaled per bone
    this.jointGeometry = new THREE.SphereGeometry(0.028, 16, 12);
    this.actors = new Map(); // actor → { index, root (first seen, as sent), shift (added to draw it), lastRoot (frame.root.position), path, segments: Map segment → { bone, joint, axes, material, jointMaterial } }

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const loop = () => {
      this.controls.update();
      this.renderer.render(this.scene, this.camera);
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const w = Math.max(this.container.clientWidth, 1);
    const h = Math.max(this.container.clientHeight, 1);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  actorFor(name, index) {
    let a = this.actors.get(name);
    if (!a) {
      a = { index, root: null, shift: new THREE.Vector3(), lastRoot: null, lastStampNs: null, path: this.newPath(), segments: new Map() };
      this.actors.set(name, a);
    }
    return a;
  }

  /**
   * Where `actor`, first seen with its root at `root`, is drawn: as sent, or beside actors it would stand
   * in. The view then turns to the middle of every actor's root, along the floor (x and y only).
   */
  place(actor, root) {
    const others = [...this.actors.values()].filter((a) => a.root).map((a) => a.root.clone().add(a.shift));
    const aside = (k) => new THREE.Vector3(0, -ACTOR_SPACING_M * k, 0);
    let k = 0;
    while (others.some((p) => p.distanceTo(root.clone().add(aside(k))) < OVERLAP_M)) k += 1;
    actor.shift.copy(aside(k));
    actor.root = root.clone();
    const placed = [...this.actors.values()].filter((a) => a.root);
    const middle = new THREE.Vector3();
    for (const a of placed) middle.add(a.root.clone().add(a.shift));
    middle.divideScalar(placed.length);
    const move = new THREE.Vector3(middle.x - this.controls.target.x, middle.y - this.controls.target.y, 0);
    this.controls.target.add(move);
    this.camera.position.add(move);
  }

  /** An empty path line: PATH_POINTS floor points (x, y, PATH_LIFT_M), `count` of them drawn. */
  newPath() {
    const points = new Float32Array(PATH_POINTS * 3);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(points, 3).setUsage(THREE.DynamicDrawUsage));
    geometry.setDrawRange(0, 0);
    const material = new THREE.LineBasicMaterial({ color: PATH_COLOUR });
    const line = new THREE.Line(geometry, material);
    line.frustumCulled = false; // its bounding sphere would have to be recomputed at every point
    this.scene.add(line);
    return { line, points, count: 0 };
  }

  /** Adds `root` (the frame's root position, as sent, at `stampNs`), projected on the floor, to the actor's path. */
  extendPath(actor, root, stampNs) {
    const path = actor.path;
    const point = (i) => new THREE.Vector2(path.points[3 * i], path.points[3 * i + 1]);
    const here = new THREE.Vector2(root.x, root.y);
    if (actor.lastRoot) {
      const gapS = Math.min(Math.max((stampNs - actor.lastStampNs) * 1e-9, 0) || 0, PATH_GAP_S);
      const moved = here.distanceTo(new THREE.Vector2(actor.lastRoot.x, actor.lastRoot.y));
      if (moved > PATH_JUMP_M + PATH_SPEED_M_S * gapS) path.count = 0;
    }
    // The last point follows the root until it is PATH_SPACING_M from the one before; then it stays.
    const moving = path.count >= 2 && point(path.count - 1).distanceTo(point(path.count - 2)) < PATH_SPACING_M;
    if (!moving) {
      if (path.count === PATH_POINTS) path.points.copyWithin(0, 3);
      else path.count += 1;
    }
    path.points.set([here.x, here.y, PATH_LIFT_M], 3 * (path.count - 1));
    path.line.position.copy(actor.shift);
    path.line.geometry.attributes.position.needsUpdate = true;
    path.line.geometry.setDrawRange(0, path.count);
  }

  /**
   * The first actor's root moved from `from` to `to` (as sent; it is drawn `shift` from there): the orbit's
   * target and the camera move along the floor by as much, so the view's angle and distance stay what the
   * user made them, and the grid goes along.
   */
  follow(from, to, shift) {
    const move = new THREE.Vector3(to.x - from.x, to.y - from.y, 0);
    this.controls.target.add(move);
    this.camera.position.add(move);
    const line = (v) => Math.round(v / FLOOR_CELL_M) * FLOOR_CELL_M;
    this.grid.position.set(line(to.x + shift.x), line(to.y + shift.y), 0);
  }

  bonesFor(actor, name) {
    let b = actor.segments.get(name);
    if (b) return b;
    const material = new THREE.MeshStandardMaterial({ color: COLOURS.initialising, roughness: 0.6 });
    const jointMaterial = new THREE.MeshStandardMaterial({ color: COLOURS.initialising, roughness: 0.6 });
    b = {
      material,
      jointMaterial,
      bone: new THREE.Mesh(this.boneGeometry, material),
      joint: new THREE.Mesh(this.jointGeometry, jointMaterial),
      axes: new THREE.AxesHelper(0.12),
    };
    this.scene.add(b.bone, b.joint, b.axes);
    actor.segments.set(name, b);
    return b;
  }

  /**
   * Shows one actor's frame. `look(segment)` gives the state to colour it by: ok, initialising, stale,
   * rejecting; `index` is the actor's place among the actors (the page's order, not the frames'): the order
   * of drawn() and, without positions, the height of its row; the first one (0) the camera follows;
   * `jointColour` (a CSS colour, or null) colours its joints and path; without it the joints take the bone's
   * colour and the path PATH_COLOUR. Returns true when the frame has positions (false: mocapd sends no forward kinematics, so
   * the axes are laid out in a row instead, a row per actor, with no path).
   */
  update(frame, look, { index = 0, jointColour = null } = {}) {
    const segments = frame.segments;
    const actor = this.actorFor(frame.actor, index);
    const hasPositions = segments.some(
      (s) => s.position.some((v) => v !== 0) || s.end.some((v) => v !== 0));
    if (hasPositions && !actor.root) this.place(actor, new THREE.Vector3(...segments[0].position));
    if (hasPositions) {
      const root = new THREE.Vector3(...frame.root.position);
      this.extendPath(actor, root, frame.stamp_ns);
      if (actor.index === 0 && actor.lastRoot) this.follow(actor.lastRoot, root, actor.shift);
      actor.lastRoot = root;
      actor.lastStampNs = frame.stamp_ns;
      actor.path.line.material.color.set(jointColour ?? PATH_COLOUR);
    }
    segments.forEach((s, i) => {
      const b = this.bonesFor(actor, s.segment);
      const p = hasPositions ? new THREE.Vector3(...s.position).add(actor.shift)
        : new THREE.Vector3(0, (i - segments.length / 2) * 0.22, 1 + 0.3 * actor.index);
      const e = new THREE.Vector3(...s.end).add(actor.shift);
      const dir = e.clone().sub(p);
      const length = dir.length();
      b.bone.visible = hasPositions && length > 1e-6;
      if (b.bone.visible) {
        b.bone.position.copy(p).addScaledVector(dir, 0.5);
        b.bone.quaternion.setFromUnitVectors(Y_AXIS, dir.divideScalar(length));
        b.bone.scale.set(1, length, 1);
      }
      b.joint.position.copy(p);
      const [w, x, y, z] = s.orientation;
      b.axes.position.copy(p);
      b.axes.quaternion.set(x, y, z, w).normalize();
      const colour = COLOURS[look(s)] ?? COLOURS.initialising;
      b.material.color.setHex(colour);
      if (jointColour) b.jointMaterial.color.set(jointColour);
      else b.jointMaterial.color.setHex(colour);
      const stale = look(s) === 'stale';
      b.joint.scale.setScalar(stale ? 1.8 : 1);
    });
    return hasPositions;
  }

  /**
   * What is drawn of each actor, in the page's order: visible bones, where its root is drawn, how far it was
   * moved, its joints' colour, the points of its path.
   */
  drawn() {
    return [...this.actors].sort(([, a], [, b]) => a.index - b.index).map(([name, a]) => {
      const first = a.segments.values().next().value;
      return {
        actor: name,
        bones: [...a.segments.values()].filter((b) => b.bone.visible).length,
        root: first ? first.joint.position.toArray() : null,
        shift: a.shift.toArray(),
        jointColour: first ? `#${first.jointMaterial.color.getHexString()}` : null,
        pathPoints: a.path.count,
      };
    });
  }

  /** The floor points [x, y] of the actor's path, oldest first, as sent (the line is drawn `shift` aside). */
  path(name) {
    const path = this.actors.get(name)?.path;
    if (!path) return [];
    return Array.from({ length: path.count }, (_, i) => [path.points[3 * i], path.points[3 * i + 1]]);
  }

  /** The camera, the orbit's target and the floor grid (its centre, side and cell), as drawn. */
  view() {
    return {
      camera: this.camera.position.toArray(),
      target: this.controls.target.toArray(),
      grid: { centre: this.grid.position.toArray(), size: FLOOR_SIZE_M, cell: FLOOR_CELL_M },
    };
  }
}
