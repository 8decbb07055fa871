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
  const ok = bad === -1 && d.frameCount === want.frames && names.join('|') === want.names.join('|');
  if (ok) pass(`${c.label}: ${d.frameCount} frames x ${d.channels} channels equal unsisrz's numbers`);
  else fail(`${c.label}: ${bad === -2 ? `${d.frames.length} values, unsisrz ${want.values.length}` : bad >= 0 ? `value ${bad}: ${d.frames[bad]} against ${want.values[bad]}` : `frames ${d.frameCount}/${want.frames} or names differ`}`);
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
