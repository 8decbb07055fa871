// SISRLoader.js - a three.js loader for .sisr files that returns what BVHLoader returns,
// { skeleton: THREE.Skeleton, clip: THREE.AnimationClip }, so a viewer switches with one line:
//
//   import { SISRLoader } from './SISRLoader.js';
//   const { skeleton, clip } = await new SISRLoader().loadAsync('walk.sisr');
//   // an archive's clip, a frame range:
//   new SISRLoader().setClip('dance/01.bvh').setFrames(100, 300).load(url, onLoad);
//
// The result is built as BVHLoader builds it from the decoded BVH text (three 0.188's
// examples/jsm/loaders/BVHLoader.js): bones named by the first word of the joint's name, End
// Sites named ENDSITE, one bone tree from the first ROOT, a position track (the position
// channels plus the OFFSET, as BVHLoader adds them) and a quaternion track (the rotation
// channels' axis rotations multiplied in the file's order) for every joint, keyframe k at
// k * frame time, the clip named 'animation' with its duration computed by three.  What it
// saves is the text: the values come straight from the WebAssembly decoder (sisr.js) as floats.
import {
  AnimationClip, Bone, FileLoader, Loader, QuaternionKeyframeTrack, Skeleton, Vector3,
  VectorKeyframeTrack,
} from 'three';
import * as sisr from './sisr.js';

class SISRLoader extends Loader {
  constructor(manager) {
    super(manager);
    this.animateBonePositions = true;
    this.animateBoneRotations = true;
    this.clipName = null; // the first clip
    this.first = 0;
    this.count = undefined; // to the end
  }

  /** The clip of an archive to load, by its path (or index). */
  setClip(clip) { this.clipName = clip; return this; }

  /** Load only frames [first, first + count). */
  setFrames(first, count) { this.first = first; this.count = count; return this; }

  load(url, onLoad, onProgress, onError) {
    const scope = this;
    const loader = new FileLoader(scope.manager);
    loader.setPath(scope.path);
    loader.setResponseType('arraybuffer');
    loader.setRequestHeader(scope.requestHeader);
    loader.setWithCredentials(scope.withCredentials);
    loader.load(url, (buffer) => {
      sisr.init().then(() => onLoad(scope.parse(buffer))).catch((e) => {
        if (onError) onError(e); else console.error(e);
        scope.manager.itemError(url);
      });
    }, onProgress, onError);
  }

  /** Decode buffer (ArrayBuffer or Uint8Array of a .sisr file, or a file sisr.open() gave,
   * which stays open); sisr.init() must have completed (load() and loadAsync() see to it). */
  parse(buffer) {
    const file = buffer instanceof sisr.SISRFile ? buffer : sisr.open(buffer);
    try {
      const i = file.clipIndex(this.clipName ?? 0);
      return build(file.skeleton(i), file.frames(i, this.first, this.count),
                   this.animateBonePositions, this.animateBoneRotations);
    } finally { if (file !== buffer) file.close(); }
  }
}

function boneName(n) { return n.endSite ? 'ENDSITE' : n.name.split(/[\s]+/)[0]; }

function build(skel, values, withPositions, withRotations) {
  const nodes = skel.nodes, C = skel.channels;
  const F = C ? values.length / C : 0;
  const ft = skel.frameTime;
  // the bone tree of the first root, in file (depth-first) order
  const bones = [];
  const threeOf = new Map();
  for (let i = 0; i < nodes.length; i++) {
    const n = nodes[i];
    if (n.parent < 0 && i !== 0) break; // BVHLoader keeps the first ROOT's tree
    const b = new Bone();
    b.name = boneName(n);
    b.position.add(new Vector3(n.offset[0], n.offset[1], n.offset[2]));
    bones.push(b);
    threeOf.set(i, b);
    if (n.parent >= 0) threeOf.get(n.parent).add(b);
  }
  const times = new Float32Array(F);
  for (let k = 0; k < F; k++) times[k] = k * ft;
  const tracks = [];
  for (let i = 0; i < nodes.length; i++) {
    const n = nodes[i];
    // BVHLoader reads one ROOT; tracks of other roots' joints could bind to its bones by name
    if (n.endSite || !threeOf.has(i)) continue;
    const pos = new Float32Array(3 * F), rot = new Float32Array(4 * F);
    // the node's channels as 0..5 (X/Y/Z position, X/Y/Z rotation), once, not per sample
    const kinds = n.channels.map((ch) => 'XYZ'.indexOf(ch[0]) + (ch.endsWith('rotation') ? 3 : 0));
    for (let k = 0; k < F; k++) {
      let px = 0, py = 0, pz = 0, qx = 0, qy = 0, qz = 0, qw = 1;
      const row = k * C + n.firstChannel;
      for (let c = 0; c < kinds.length; c++) {
        const v = values[row + c], kind = kinds[c];
        if (kind === 0) px = v;
        else if (kind === 1) py = v;
        else if (kind === 2) pz = v;
        else {
          // q = q * (rotation by v degrees about the axis), as Quaternion.multiply does
          const h = (v * Math.PI / 180) / 2, s = Math.sin(h), w = Math.cos(h);
          const bx = kind === 3 ? s : 0, by = kind === 4 ? s : 0, bz = kind === 5 ? s : 0;
          const x = qx * w + qw * bx + qy * bz - qz * by;
          const y = qy * w + qw * by + qz * bx - qx * bz;
          const z = qz * w + qw * bz + qx * by - qy * bx;
          qw = qw * w - qx * bx - qy * by - qz * bz;
          qx = x; qy = y; qz = z;
        }
      }
      pos[3 * k] = px + n.offset[0];
      pos[3 * k + 1] = py + n.offset[1];
      pos[3 * k + 2] = pz + n.offset[2];
      rot[4 * k] = qx; rot[4 * k + 1] = qy; rot[4 * k + 2] = qz; rot[4 * k + 3] = qw;
    }
    const name = boneName(n);
    if (withPositions) tracks.push(new VectorKeyframeTrack(name + '.position', times, pos));
    if (withRotations) tracks.push(new QuaternionKeyframeTrack(name + '.quaternion', times, rot));
  }
  return { skeleton: new Skeleton(bones), clip: new AnimationClip('animation', -1, tracks) };
}

export { SISRLoader };
