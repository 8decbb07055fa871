// tests/web/decode.mjs - the WebAssembly decoder (web/sisr.js) against unsisrz, in node.
//
//   node tests/web/decode.mjs CASES.json
//
// CASES.json (written by tests/web/run.sh): {"clips": [{"sisr", "bvh", "clip"?, "first"?,
// "count"?, "label"}], "archives": [{"sisr", "names": [...]}], "bad": [{"sisr", "kind"}]}.
// A clip case: decode (or decodeRange) gives, value for value, the numbers of unsisrz's text
// of the same clip and range, each as float32 (compared as numbers), and the same frame count,
// channel count and joint names.  An archive: listClips names its clips in order.  A bad file:
// SISRError of the C decoder's class (below).  One PASS/FAIL line per case.
import { readFileSync } from 'node:fs';
import * as sisr from '../../web/sisr.js';

const cases = JSON.parse(readFileSync(process.argv[2], 'utf8'));
await sisr.init();
let failed = 0;
const pass = (m) => console.log(`PASS web decode: ${m}`);
const fail = (m) => { failed++; console.log(`FAIL web decode: ${m}`); };

function parseText(text) {
  const lines = text.split(/\r\n|\r|\n/);
  const m = lines.findIndex((l) => l.startsWith('Frame Time:'));
  const names = [];
  for (const l of lines.slice(0, m)) {
    const t = l.trim().split(/\s+/);
    if (t[0] === 'ROOT' || t[0] === 'JOINT') names.push(l.trim().slice(t[0].length).trim());
  }
  const frames = Number(lines[m - 1].split(':')[1]);
  const values = lines.slice(m + 1).join(' ').trim().split(/\s+/).filter((x) => x.length).map(Number);
  return { names, frames, values };
}

// The 'world' and 'local_qt' layouts against this test's own kinematics of the decoded
// channels (SPEC.md 10.1: the OFFSET with the position channels in place of its components,
// then the rotation channels in the order listed, degrees), in doubles by 3x3 matrices.
function layoutError(skel, ch, world, qt) {
  const N = skel.nodes.length, C = skel.channels, F = ch.length / C;
  const J = skel.nodes.filter((n) => !n.endSite).length;
  let we = 0, qe = 0, te = 0, size = 1;
  const R = new Array(N), P = new Array(N);
  const mul = (a, b) => [0, 1, 2].flatMap((i) => [0, 1, 2].map((j) => a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]));
  for (let k = 0; k < F; k++) {
    let jj = 0;
    for (let i = 0; i < N; i++) {
      const n = skel.nodes[i];
      const t = [...n.offset];
      let r = [1, 0, 0, 0, 1, 0, 0, 0, 1], q = [0, 0, 0, 1];
      n.channels.forEach((name, c) => {
        const v = ch[k * C + n.firstChannel + c], ax = 'XYZ'.indexOf(name[0]);
        if (name.endsWith('position')) { t[ax] = v; return; }
        const a = v * Math.PI / 180, co = Math.cos(a), si = Math.sin(a);
        const m = [1, 0, 0, 0, 1, 0, 0, 0, 1], j1 = (ax + 1) % 3, j2 = (ax + 2) % 3;
        m[3 * j1 + j1] = co; m[3 * j2 + j2] = co; m[3 * j1 + j2] = -si; m[3 * j2 + j1] = si;
        r = mul(r, m);
        const s = Math.sin(a / 2), b = [0, 0, 0, Math.cos(a / 2)];
        b[ax] = s;
        q = [q[3] * b[0] + q[0] * b[3] + q[1] * b[2] - q[2] * b[1], q[3] * b[1] - q[0] * b[2] + q[1] * b[3] + q[2] * b[0],
             q[3] * b[2] + q[0] * b[1] - q[1] * b[0] + q[2] * b[3], q[3] * b[3] - q[0] * b[0] - q[1] * b[1] - q[2] * b[2]];
      });
      if (n.parent < 0) { P[i] = t; R[i] = r; } else {
        const pr = R[n.parent], pp = P[n.parent];
        P[i] = [0, 1, 2].map((x) => pp[x] + pr[3 * x] * t[0] + pr[3 * x + 1] * t[1] + pr[3 * x + 2] * t[2]);
        R[i] = mul(pr, r);
      }
      for (let x = 0; x < 3; x++) {
        we = Math.max(we, Math.abs(world[(k * N + i) * 3 + x] - P[i][x]));
        size = Math.max(size, Math.abs(P[i][x]));
      }
      if (!n.endSite) {
        const g = qt.subarray((k * J + jj) * 7, (k * J + jj) * 7 + 7);
        const dot = Math.abs(g[0] * q[0] + g[1] * q[1] + g[2] * q[2] + g[3] * q[3]);
        qe = Math.max(qe, 1 - dot, g[3] < 0 ? 1 : 0);
        for (let x = 0; x < 3; x++) te = Math.max(te, Math.abs(g[4 + x] - t[x]));
        jj++;
      }
    }
  }
  return { world: we, quat: qe, trans: te, size };
}

for (const c of cases.clips) {
  const bytes = readFileSync(c.sisr);
  const want = parseText(readFileSync(c.bvh, 'latin1'));
  let d;
  try {
    d = c.first !== undefined ? sisr.decodeRange(bytes, c.first, c.count, { clip: c.clip })
                              : sisr.decode(bytes, { clip: c.clip });
  } catch (e) { fail(`${c.label}: ${e.message}`); continue; }
  let bad = -1;
  if (d.frames.length !== want.values.length) bad = -2;
  else for (let i = 0; i < want.values.length; i++) if (Math.fround(want.values[i]) !== d.frames[i]) { bad = i; break; }
  const names = d.skeleton.nodes.filter((n) => !n.endSite).map((n) => n.name);
  let ok = bad === -1 && d.frameCount === want.frames && names.join('|') === want.names.join('|');
  // the text too, byte for byte unsisrz's (the same range)
  const f = sisr.open(bytes);
  try {
    const text = f.text(c.clip ?? 0, c.first ?? 0, c.count ?? 0);
    if (text !== readFileSync(c.bvh, 'latin1') && text !== readFileSync(c.bvh, 'utf8')) { ok = false; bad = -3; }
    if (c.layouts) {
      const e = layoutError(f.skeleton(c.clip ?? 0), d.frames, f.frames(c.clip ?? 0, 0, undefined, 'world'),
                            f.frames(c.clip ?? 0, 0, undefined, 'local_qt'));
      if (!(e.world <= 1e-4 * e.size && e.quat <= 1e-5 && e.trans <= 1e-4 * e.size)) { ok = false; bad = -4; c.e = e; }
    }
  } finally { f.close(); }
  if (ok) pass(`${c.label}: ${d.frameCount} frames x ${d.channels} channels equal unsisrz's numbers`);
  else fail(`${c.label}: ${bad === -2 ? `${d.frames.length} values, unsisrz ${want.values.length}` : bad >= 0 ? `value ${bad}: ${d.frames[bad]} against ${want.values[bad]}` : bad === -3 ? 'the text differs from unsisrz\'s' : bad === -4 ? `layouts: ${JSON.stringify(c.e)}` : `frames ${d.frameCount}/${want.frames} or names differ`}`);
}

for (const a of cases.archives) {
  const got = sisr.listClips(readFileSync(a.sisr)).map((c) => c.name);
  if (got.join('|') === a.names.join('|')) pass(`archive ${a.label}: lists ${got.length} clips in order`);
  else fail(`archive ${a.label}: lists ${got.join(',')}, expected ${a.names.join(',')}`);
}

// A bad file, read two ways: its values (which check the compressed sections) and its text
// (which also checks what only the text depends on, such as the index's output size); any
// error must be of the file's class, and the text must fail.
for (const b of cases.bad) {
  const bytes = readFileSync(b.sisr);
  const msgs = [];
  for (const how of ['values', 'text']) {
    try {
      const f = sisr.open(bytes);
      try {
        for (let i = 0; i < f.clips.length; i++) {
          if (how === 'values') { f.info(i); f.frames(i); f.frames(i, 0, undefined, 'world'); }
          else f.text(i);
        }
      } finally { f.close(); }
      if (how === 'text') msgs.push(`its text decoded, expected ${b.kind}`);
    } catch (e) {
      if (!(e instanceof sisr.SISRError && (e.kind === b.kind || e.kind === b.alt))) {
        msgs.push(`${how}: ${e.kind || e.message} (${e.message}), expected ${b.kind}`);
      } else if (how === 'text') msgs.push(`ok ${e.kind}: ${e.message}`);
    }
  }
  if (msgs.length === 1 && msgs[0].startsWith('ok ')) pass(`${b.label}: ${msgs[0].slice(3)}`);
  else fail(`${b.label}: ${msgs.filter((m) => !m.startsWith('ok ')).join('; ')}`);
}
// misuse: a closed file, frame numbers that are not whole numbers, init() called twice at once
{
  const bytes = readFileSync(cases.clips[0].sisr);
  const f = sisr.open(bytes);
  const n = f.clips[0].frames;
  const bad = [[-1, 2], [0.5, 2], [NaN, 1], [0, n + 1], [2 ** 60, 1]];
  const refused = bad.filter(([a, b]) => {
    try { f.frames(0, a, b); return false; } catch (e) { return e instanceof sisr.SISRError && e.kind === 'param'; }
  }).length + bad.filter(([a, b]) => {
    try { f.text(0, a, b); return false; } catch (e) { return e instanceof sisr.SISRError && e.kind === 'param'; }
  }).length;
  f.close();
  let closed = false;
  try { f.info(0); } catch (e) { closed = e instanceof sisr.SISRError && e.kind === 'param'; }
  const [p, q] = [sisr.init(), sisr.init()];
  await Promise.all([p, q]);
  const again = sisr.decode(bytes).frameCount === n;
  if (refused === 2 * bad.length - 1 && closed && again) pass('misuse: bad frame numbers and a closed file are SISRError param; init() twice is one module');
  else fail(`misuse: refused ${refused} of ${2 * bad.length - 1}, closed ${closed}, again ${again}`);
}
process.exit(failed ? 1 : 0);
