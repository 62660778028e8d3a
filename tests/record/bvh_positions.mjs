// SPDX-License-Identifier: MIT
// The independent reading of a BVH: three.js's BVHLoader parses the file (any console.error or
// console.warn of the loader fails the run), an AnimationMixer plays its clip, and every bone's world
// position is printed at every frame, as JSON on stdout:
//   {"frames": N, "frame_time": s, "joints": ["pelvis", ..., "head.end", ...], "positions": [[x, y, z], ...]}
// with one position per joint per frame, frame-major; an End Site is named after its joint + ".end".
// Usage: MOCAP_THREE_NODE_MODULES=DIR node bvh_positions.mjs FILE.bvh
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const complaints = [];
for (const level of ['error', 'warn']) {
  console[level] = (...args) => complaints.push(`console.${level}: ${args.join(' ')}`);
}
function fail(message) {
  process.stderr.write(`bvh_positions: ${message}\n`);
  process.exit(1);
}

const modules = process.env.MOCAP_THREE_NODE_MODULES;
if (!modules) fail('MOCAP_THREE_NODE_MODULES is not set (the folder holding three/)');
const file = process.argv[2];
if (!file) fail('usage: bvh_positions.mjs FILE.bvh');
const THREE = await import(pathToFileURL(path.join(modules, 'three/build/three.module.js')).href);
const { BVHLoader } = await import(
  pathToFileURL(path.join(modules, 'three/examples/jsm/loaders/BVHLoader.js')).href);

let result;
try {
  result = new BVHLoader().parse(fs.readFileSync(file, 'utf8'));
} catch (e) {
  fail(`${file}: BVHLoader threw: ${e}`);
}
if (complaints.length > 0) fail(`${file}: ${complaints.join('; ')}`);

const bones = result.skeleton.bones;
const root = bones[0];
const joints = bones.map((b) => (b.name === 'ENDSITE' ? `${b.parent.name}.end` : b.name));
const times = result.clip.tracks[0].times;
const mixer = new THREE.AnimationMixer(root);
const action = mixer.clipAction(result.clip);
action.setLoop(THREE.LoopOnce);
action.clampWhenFinished = true;
action.play();
const positions = [];
const p = new THREE.Vector3();
for (let k = 0; k < times.length; k++) {
  mixer.setTime(times[k]);  // the keyframe's own time, as the track stores it
  root.updateMatrixWorld(true);
  for (const b of bones) {
    b.getWorldPosition(p);
    positions.push([p.x, p.y, p.z]);
  }
}
if (complaints.length > 0) fail(`${file}: ${complaints.join('; ')}`);
const frameTime = times.length > 1 ? times[1] - times[0] : 0;
process.stdout.write(JSON.stringify({ frames: times.length, frame_time: frameTime, joints, positions }));
