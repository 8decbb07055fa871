// tests/web/loader.mjs - SISRLoader against three.js's BVHLoader, in node.
//
//   node tests/web/loader.mjs CASES.json      ({"clips": [{"sisr", "bvh", "label", "clip"?,
//                                              "first"?, "count"?}]}: setClip, setFrames)
//
// For each clip: BVHLoader.parse(unsisrz's text) and SISRLoader.parse(the .sisr bytes) must
// give the same bones (names, parents, rest positions), the same tracks (names, times) and,
// played by an AnimationMixer at every frame's time, the same world position of every bone
// within 1e-4 of the clip's size (float32 values against BVHLoader's parseFloat doubles).
import { readFileSync } from 'node:fs';
import { AnimationMixer, Group, Vector3 } from '../../web/node_modules/three/build/three.module.js';
import { BVHLoader } from '../../web/node_modules/three/examples/jsm/loaders/BVHLoader.js';
import { SISRLoader } from '../../web/SISRLoader.js';
import * as sisr from '../../web/sisr.js';

const cases = JSON.parse(readFileSync(process.argv[2], 'utf8'));
await sisr.init();
let failed = 0;

function world(result, frames, ft) {
  const root = new Group();
  root.add(result.skeleton.bones[0]);
  const mixer = new AnimationMixer(root);
  mixer.clipAction(result.clip).play();
  const out = [];
  const v = new Vector3();
  for (let k = 0; k < frames; k++) {
    mixer.setTime(k * ft);
    root.updateMatrixWorld(true);
    for (const b of result.skeleton.bones) { b.getWorldPosition(v); out.push(v.x, v.y, v.z); }
  }
  return out;
}

for (const c of cases.clips) {
  const text = readFileSync(c.bvh, 'latin1');
  const a = new BVHLoader().parse(text);
  const loader = new SISRLoader();
  if (c.clip) loader.setClip(c.clip);
  if (c.first !== undefined) loader.setFrames(c.first, c.count);
  const b = loader.parse(readFileSync(c.sisr));
  const msgs = [];
  const ba = a.skeleton.bones, bb = b.skeleton.bones;
  if (ba.map((x) => x.name).join('|') !== bb.map((x) => x.name).join('|')) msgs.push('bone names');
  if (ba.map((x) => x.parent && x.parent.name).join('|') !== bb.map((x) => x.parent && x.parent.name).join('|')) msgs.push('parents');
  if (ba.some((x, i) => x.position.distanceTo(bb[i].position) > 1e-9)) msgs.push('rest positions');
  const ta = a.clip.tracks, tb = b.clip.tracks;
  if (ta.map((t) => t.name).join('|') !== tb.map((t) => t.name).join('|')) msgs.push('track names');
  if (ta.some((t, i) => t.times.length !== tb[i].times.length || t.times.some((x, j) => x !== tb[i].times[j]))) msgs.push('track times');
  if (Math.abs(a.clip.duration - b.clip.duration) > 1e-9) msgs.push('duration');
  const frames = ta[0].times.length;
  const ft = frames > 1 ? ta[0].times[1] - ta[0].times[0] : 0;
  let dev = 0, size = 1;
  if (!msgs.length) {
    const wa = world(a, frames, ft), wb = world(b, frames, ft);
    for (let i = 0; i < wa.length; i++) { dev = Math.max(dev, Math.abs(wa[i] - wb[i])); size = Math.max(size, Math.abs(wa[i])); }
    if (dev > 1e-4 * size) msgs.push(`world positions differ by ${dev} (size ${size})`);
  }
  if (msgs.length) { failed++; console.log(`FAIL web loader: ${c.label}: ${msgs.join(', ')}`); }
  else console.log(`PASS web loader: ${c.label}: ${bb.length} bones x ${frames} frames, world positions within ${dev.toPrecision(2)} of BVHLoader's (size ${size.toPrecision(3)})`);
}
process.exit(failed ? 1 : 0);
