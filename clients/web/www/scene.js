// SPDX-License-Identifier: MIT
// The 3D view: one bone per segment from its origin (proximal joint) to its distal end, both from the
// daemon's forward kinematics in the skeleton frame (z up, metres), with the segment's axes at its origin
// and a colour for its sensor's state.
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

    const grid = new THREE.GridHelper(4, 16, 0x3a424d, 0x262c34);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in x-z; the floor is x-y here
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.3)); // the skeleton frame at the origin
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303030, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);

    this.boneGeometry = new THREE.CylinderGeometry(0.018, 0.018, 1, 12); // along y, height 1: scaled per bone
    this.jointGeometry = new THREE.SphereGeometry(0.028, 16, 12);
    this.bones = new Map(); // segment → { bone, joint, axes, material }
    this.layoutFallback = false;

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

  bonesFor(name) {
    let b = this.bones.get(name);
    if (b) return b;
    const material = new THREE.MeshStandardMaterial({ color: COLOURS.initialising, roughness: 0.6 });
    b = {
      material,
      bone: new THREE.Mesh(this.boneGeometry, material),
      joint: new THREE.Mesh(this.jointGeometry, material),
      axes: new THREE.AxesHelper(0.12),
    };
    this.scene.add(b.bone, b.joint, b.axes);
    this.bones.set(name, b);
    return b;
  }

  /**
   * Shows one frame. `look(segment)` gives the state to colour it by: ok, initialising, stale, rejecting.
   * Returns true when the frame has positions (false: mocapd sends no forward kinematics, so the axes are
   * laid out in a row instead).
   */
  update(frame, look) {
    const segments = frame.segments;
    const hasPositions = segments.some(
      (s) => s.position.some((v) => v !== 0) || s.end.some((v) => v !== 0));
    segments.forEach((s, i) => {
      const b = this.bonesFor(s.segment);
      const p = hasPositions ? new THREE.Vector3(...s.position) : new THREE.Vector3(0, (i - segments.length / 2) * 0.22, 1);
      const e = new THREE.Vector3(...s.end);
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
      const stale = look(s) === 'stale';
      b.joint.scale.setScalar(stale ? 1.8 : 1);
    });
    return hasPositions;
  }
}
