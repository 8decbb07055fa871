// tests/clients/three_fk.mjs - world positions of a decoded BVH file, as three.js's BVHLoader
// computes them, compared with three.js's own positions for the original file.
//
//   SISR_THREE_MODULES=build/clients/node_modules node tests/clients/three_fk.mjs \
//       ORIG.bvh STEP LABEL DECODED.bvh ROT_DEG POS_BOUND [LABEL DECODED.bvh ROT_DEG POS_BOUND ...]
//
// Each file is read as text and given to new BVHLoader().parse(text) (no DOM, no fetch).  The
// loader reports most problems only through console.error/console.warn and carries on, so every
// such call during parse() is counted, and a decoded file that causes any is a failure.  World
// positions: an AnimationMixer on the root bone plays the clip (LoopOnce, clampWhenFinished so
// that the last frame does not wrap to frame 0), mixer.setTime(times[k]) for frames
// 0, STEP, 2*STEP, ... and the last one (in increasing order), root.updateMatrixWorld(true),
// bone.getWorldPosition() for every bone (the loader's bones are the joints and End Sites in
// file order).  three.js ADDS position channels to OFFSET (Blender replaces); both files are
// read the same way, so three.js is compared with three.js only.
//
// Output: one line per decoded file, the same fields as tests/clients/blender_fk.py:
//   FKRESULT label=.. status=PASS|FAIL frames=.. checked=.. points=.. max_ratio=.. worst=POINT@FRAME
//            dev_worst=.. tol_worst=.. max_dev=.. tol_min=.. tol_max=.. import_s=.. time_s=.. notes=..
// Exit status: 0 pass, 1 a deviation above tolerance / a mismatch / console output while parsing
// the decoded file, 2 the loader threw.
//
// Tolerance (derivation in blender_fk.py's header and tests/clients/README.md), per point P and
// frame:  tol(P) = sum over joints A above P of n_A * e * L(A -> P)
//                + sum over joints J on the chain (P included) of m_J * p  + 1e-3
// with n_A/m_J the number of rotation/position channels, e the rotation bound in radians, p the
// position bound, and L(A -> P) the path length of bones from A to P, each bone's length read off
// three.js's positions for the original (= |OFFSET| for a joint without position channels; for
// a joint with position channels, |OFFSET + channel values| in that frame, three.js's semantics).
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const modules = resolve(process.env.SISR_THREE_MODULES || 'build/clients/node_modules');
const url = (p) => pathToFileURL(join(modules, 'three', p)).href;
const THREE = await import(url('build/three.module.js'));
const { BVHLoader } = await import(url('examples/jsm/loaders/BVHLoader.js'));

// Our own reading of the HIERARCHY (depth-first file order, End Sites included, as the loader
// lists its bones): parent index, End Site or not, rotation and position channel counts.
function parseHierarchy(text) {
  const nodes = [], stack = [];
  for (const raw of text.split(/\r\n|\r|\n/)) {
    const tok = raw.trim().split(/\s+/);
    if (tok[0] === '') continue;
    const kw = tok[0].toLowerCase();
    if (kw === 'root' || kw === 'joint') {
      nodes.push({ name: tok.slice(1).join(' '), end: false, nrot: 0, npos: 0,
        parent: stack.length ? stack[stack.length - 1] : -1 });
    } else if (kw === 'end') {
      const par = stack[stack.length - 1];
      nodes.push({ name: nodes[par].name + '/End', end: true, nrot: 0, npos: 0, parent: par });
    } else if (kw === '{') stack.push(nodes.length - 1);
    else if (kw === '}') stack.pop();
    else if (kw === 'channels') {
      const ch = tok.slice(2).map((c) => c.toLowerCase());
      nodes[nodes.length - 1].nrot = ch.filter((c) => c.endsWith('rotation')).length;
      nodes[nodes.length - 1].npos = ch.filter((c) => c.endsWith('position')).length;
    } else if (kw === 'motion') break;
  }
  return nodes;
}

// parse() with console.error/warn counted (and kept) instead of printed.
function load(path) {
  const text = readFileSync(path, 'utf8');
  const msgs = [];
  const saved = { error: console.error, warn: console.warn };
  console.error = (...a) => msgs.push('error: ' + a.join(' '));
  console.warn = (...a) => msgs.push('warn: ' + a.join(' '));
  const t0 = performance.now();
  let result, error = null;
  try {
    result = new BVHLoader().parse(text);
  } catch (e) {
    error = e;
  } finally {
    console.error = saved.error;
    console.warn = saved.warn;
  }
  return { text, result, error, msgs, seconds: (performance.now() - t0) / 1000 };
}

// positions[i][j]: world position of bone j at the i-th evaluated frame; also the mixer's
// console output (binding problems would show here).
function positions(result, frames) {
  const bones = result.skeleton.bones;
  const root = bones[0];
  const msgs = [];
  const saved = { error: console.error, warn: console.warn };
  console.error = (...a) => msgs.push('error: ' + a.join(' '));
  console.warn = (...a) => msgs.push('warn: ' + a.join(' '));
  try {
    const mixer = new THREE.AnimationMixer(root);
    const action = mixer.clipAction(result.clip);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    action.play();
    const times = result.clip.tracks[0].times;
    const out = [];
    for (const f of frames) {
      mixer.setTime(times[f]);
      root.updateMatrixWorld(true);
      out.push(bones.map((b) => b.getWorldPosition(new THREE.Vector3())));
    }
    return { out, msgs };
  } finally {
    console.error = saved.error;
    console.warn = saved.warn;
  }
}

function tolerance(nodes, xo, rotRad, posBound) {
  const cst = [], anc = [];
  nodes.forEach((n) => {
    let c = 1e-3 + (n.end ? 0 : n.npos * posBound);
    const lst = [];
    for (let a = n.parent; a >= 0; a = nodes[a].parent) {
      c += nodes[a].npos * posBound;
      if (nodes[a].nrot) lst.push([a, nodes[a].nrot * rotRad]);
    }
    cst.push(c);
    anc.push(lst);
  });
  return xo.map((row) => {
    const depth = new Array(nodes.length).fill(0);   // path length of bones from the root
    nodes.forEach((n, j) => {
      if (n.parent >= 0) depth[j] = depth[n.parent] + row[j].distanceTo(row[n.parent]);
    });
    return nodes.map((n, j) => anc[j].reduce((s, [a, w]) => s + w * (depth[j] - depth[a]), cst[j]));
  });
}

const frameCount = (result) => result.clip.tracks[0].times.length;
const noteText = (list) => (list.length ? [...new Set(list)].join('|') : '-').replace(/\s+/g, '_');

const args = process.argv.slice(2);
const [origPath, stepArg] = args;
const step = Math.max(1, parseInt(stepArg, 10) || 1);
const t0 = performance.now();
const orig = load(origPath);
if (orig.error) {
  console.log(`FKINFO original failed to load: ${orig.error}`);
  process.exit(2);
}
const nodes = parseHierarchy(orig.text);
const nfr = frameCount(orig.result);
const frames = [];
for (let f = 0; f < nfr; f += step) frames.push(f);
if (frames[frames.length - 1] !== nfr - 1) frames.push(nfr - 1);
const po = positions(orig.result, frames);
const xo = po.out;
console.log(`FKINFO original frames=${nfr} import_s=${orig.seconds.toFixed(2)} ` +
  `total_s=${((performance.now() - t0) / 1000).toFixed(2)} console_calls=${orig.msgs.length} ` +
  `notes=${noteText([...orig.msgs, ...po.msgs])}`);

let exitCode = 0;
for (let k = 2; k + 4 <= args.length; k += 4) {
  const [label, decPath, rotDeg, posB] = args.slice(k, k + 4);
  const t1 = performance.now();
  const dec = load(decPath);
  const notes = [...dec.msgs];
  let line = `FKRESULT label=${label}`;
  if (dec.error) {
    notes.push(`loader threw: ${dec.error}`);
    console.log(`${line} status=FAIL frames=0 checked=0 points=${nodes.length} ` +
      `import_s=${dec.seconds.toFixed(2)} time_s=${dec.seconds.toFixed(2)} notes=${noteText(notes)}`);
    exitCode = 2;
    continue;
  }
  let status = dec.msgs.length ? 'FAIL' : 'PASS';   // any console.error/warn while parsing
  let comparable = true;                              // same skeleton and frame count
  const nodesD = parseHierarchy(dec.text);
  const key = (ns) => JSON.stringify(ns.map((n) => [n.name, n.parent, n.end]));
  const mismatch = (why) => { status = 'FAIL'; comparable = false; notes.push(why); };
  if (key(nodes) !== key(nodesD)) mismatch('skeleton differs from the original');
  const bonesD = dec.result.skeleton.bones.length;
  if (bonesD !== nodes.length) mismatch(`loader made ${bonesD} bones, expected ${nodes.length}`);
  const nfd = frameCount(dec.result);
  if (nfd !== nfr) mismatch(`three.js sees ${nfd} frames, original ${nfr}`);
  if (comparable) {
    const pd = positions(dec.result, frames);
    notes.push(...pd.msgs.filter((m) => !po.msgs.includes(m)));
    const xd = pd.out;
    // rotDeg "fk": a file made with --max-fk-error, posB its world-space bound D
    const tol = rotDeg === 'fk'
      ? xo.map((row) => row.map(() => parseFloat(posB) + 1e-3))
      : tolerance(nodes, xo, (parseFloat(rotDeg) * Math.PI) / 180, parseFloat(posB));
    let maxDev = 0, best = [-1, 0, 0, 0], tmin = Infinity, tmax = 0;
    for (let i = 0; i < frames.length; i++) {
      for (let j = 0; j < nodes.length; j++) {
        let d = xd[i][j].distanceTo(xo[i][j]);
        if (!Number.isFinite(d)) d = Infinity;
        maxDev = Math.max(maxDev, d);
        tmin = Math.min(tmin, tol[i][j]);
        tmax = Math.max(tmax, tol[i][j]);
        if (d / tol[i][j] > best[0]) best = [d / tol[i][j], i, j, tol[i][j]];
      }
    }
    if (!(best[0] <= 1.0)) status = 'FAIL';
    const g = (x) => Number(x.toPrecision(4));
    line += ` status=${status} frames=${nfr} checked=${frames.length} points=${nodes.length}` +
      ` max_ratio=${best[0].toFixed(4)} worst=${nodes[best[2]].name.replace(/\s+/g, '_')}@${frames[best[1]]}` +
      ` dev_worst=${g(best[0] * best[3])} tol_worst=${g(best[3])} max_dev=${g(maxDev)}` +
      ` tol_min=${g(tmin)} tol_max=${g(tmax)}`;
  } else {
    line += ` status=FAIL frames=${nfd} checked=0 points=${nodes.length}`;
  }
  line += ` import_s=${dec.seconds.toFixed(2)} time_s=${((performance.now() - t1) / 1000).toFixed(2)}` +
    ` console_calls=${dec.msgs.length} notes=${noteText(notes)}`;
  console.log(line);
  if (status !== 'PASS' && exitCode === 0) exitCode = 1;
}
process.exit(exitCode);
