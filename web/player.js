// player.js - web/index.html: open or drop a .sisr file (an archive: pick a clip), play,
// pause, scrub, change the speed; the skeleton drawn with three.js.  Query parameters, for
// links and tests: ?file=URL (load it), &clip=NAME, &frame=K (show frame K, paused).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import * as sisr from './sisr.js';
import { SISRLoader } from './SISRLoader.js';

const $ = (id) => document.getElementById(id);
const view = $('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2026);
const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1e6);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 2));
let grid = null, helper = null, root = null, mixer = null, action = null;
let file = null, frames = 0, frameTime = 0, playing = false, speed = 1, last = 0, clock = 0;

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

function showError(e) { $('error').textContent = e ? String(e.message || e) : ''; }

function fmtBytes(n) { return n >= 1e6 ? (n / 1e6).toFixed(2) + ' MB' : (n / 1e3).toFixed(1) + ' kB'; }

function describe(info, clipName) {
  const bound = info.lossless ? 'lossless'
    : info.maxFkError > 0 ? `every joint within ${(info.maxFkError * (info.cmPerUnit || 1)).toPrecision(3)} ${info.cmPerUnit ? 'cm' : 'units'}`
    : info.meanError > 0 ? `mean ${info.meanError} deg`
    : `max ${info.maxError} deg, ${info.maxPosError.toPrecision(3)} units`;
  const ratio = info.originalSize / Math.max(1, info.compressedSize);
  $('about').textContent = `${clipName}: ${info.frames} frames at ${(1 / info.frameTime).toFixed(2)} fps, ` +
    `${info.joints} joints; ${bound}; ${fmtBytes(info.originalSize)} of BVH in ${fmtBytes(info.compressedSize)} ` +
    `(${ratio.toFixed(1)}:1)`;
}

function setFrame(k) {
  k = Math.max(0, Math.min(frames - 1, Math.round(k)));
  show(k * frameTime);
  $('frame').textContent = String(k);
  $('scrub').value = String(k);
  return k;
}

// The pose at playback time t (seconds), clamped to the clip: a finished LoopOnce action
// stays paused, so it is reset before each setTime.
function show(t) {
  if (!mixer) return;
  clock = Math.max(0, Math.min(t, action.getClip().duration));
  action.reset();
  mixer.setTime(clock);
}

function currentFrame() { return Math.min(frames - 1, Math.floor(clock / frameTime + 1e-6)); }

function loadClip(clip) {
  showError('');
  const loader = new SISRLoader();
  if (clip !== undefined) loader.setClip(clip);
  const { skeleton, clip: anim } = loader.parse(file);
  const index = file.clipIndex(clip ?? 0);
  const info = file.info(index), name = file.clips[index].name;
  if (root) scene.remove(root);
  if (helper) scene.remove(helper);
  if (grid) scene.remove(grid);
  root = new THREE.Group();
  root.add(skeleton.bones[0]);
  scene.add(root);
  helper = new THREE.SkeletonHelper(root);
  helper.material.linewidth = 2;
  scene.add(helper);
  mixer = new THREE.AnimationMixer(root);
  action = mixer.clipAction(anim);
  // the last frame is at the clip's end: a repeating action would wrap it to frame 0
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  frames = info.frames;
  frameTime = info.frameTime;
  show(0);
  root.updateMatrixWorld(true);
  // frame the first pose
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  for (const b of skeleton.bones) box.expandByPoint(b.getWorldPosition(v));
  const size = box.getSize(new THREE.Vector3()).length() || 1, center = box.getCenter(new THREE.Vector3());
  grid = new THREE.GridHelper(size * 4, 20, 0x556070, 0x333a45);
  grid.position.y = box.min.y;
  scene.add(grid);
  controls.target.copy(center);
  camera.position.copy(center).addScaledVector(new THREE.Vector3(0.5, 0.2, 1).normalize(), size * 1.75);
  camera.near = size / 100; camera.far = size * 100; camera.updateProjectionMatrix();
  controls.update();
  $('frames').textContent = String(frames);
  $('scrub').max = String(Math.max(0, frames - 1));
  $('scrub').disabled = false;
  $('play').disabled = false;
  describe(info, name);
  setFrame(0);
}

async function openBytes(b, clip) {
  await sisr.init();
  const opened = sisr.open(b); // before the old file goes: a bad file leaves the clip shown
  if (file) file.close();
  file = opened;
  const list = file.clips;
  const sel = $('clip');
  sel.replaceChildren(...list.map((c, i) => new Option(`${c.name} (${c.frames} frames)`, String(i))));
  sel.hidden = list.length < 2;
  const want = clip === undefined ? 0 : list.findIndex((c) => c.name === clip);
  if (want < 0) throw new Error(`no clip named ${clip}`);
  sel.value = String(want);
  loadClip(want);
  $('drop').style.display = 'none';
}

function play(on) {
  playing = on;
  $('play').textContent = on ? 'Pause' : 'Play';
  last = performance.now();
}

$('play').onclick = () => play(!playing);
$('speed').onchange = (e) => { speed = Number(e.target.value); };
$('scrub').oninput = (e) => { play(false); setFrame(Number(e.target.value)); };
$('clip').onchange = (e) => {
  play(false);
  try { loadClip(Number(e.target.value)); } catch (err) { showError(err); }
};
$('file').onchange = async (e) => {
  const file = e.target.files[0];
  if (file) openBytes(new Uint8Array(await file.arrayBuffer())).catch(showError);
};
window.addEventListener('dragover', (e) => { e.preventDefault(); $('drop').classList.add('over'); });
window.addEventListener('dragleave', () => $('drop').classList.remove('over'));
window.addEventListener('drop', async (e) => {
  e.preventDefault();
  $('drop').classList.remove('over');
  const file = e.dataTransfer.files[0];
  if (file) openBytes(new Uint8Array(await file.arrayBuffer())).catch(showError);
});

function tick(now) {
  if (playing && mixer) {
    const dt = (now - last) / 1000 * speed;
    last = now;
    const t = clock + dt;
    show(t > action.getClip().duration + frameTime / 2 ? 0 : t); // loop: the last frame, then the first
    const k = currentFrame();
    $('frame').textContent = String(k);
    $('scrub').value = String(k);
  }
  controls.update();
  renderer.render(scene, camera);
  report();
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);

// ?file=URL&clip=NAME&frame=K; &report=URL (tests): after 30 animation frames of playing,
// POST {frame, frames, error} there
const q = new URLSearchParams(location.search);
let ticks = 0;
function report() {
  if (!q.get('report') || !playing || ++ticks !== 30) return;
  fetch(q.get('report'), { method: 'POST', body: JSON.stringify({
    frame: Number($('frame').textContent), frames, error: $('error').textContent }) }).catch(() => {});
}
if (q.get('file')) {
  fetch(q.get('file')).then((r) => {
    if (!r.ok) throw new Error(`${q.get('file')}: ${r.status}`);
    return r.arrayBuffer();
  }).then((b) => openBytes(new Uint8Array(b), q.get('clip') ?? undefined)).then(() => {
    if (q.get('frame')) setFrame(Number(q.get('frame')));
    else play(true);
    renderer.render(scene, camera);
    document.body.dataset.ready = '1';
  }).catch(showError);
}
