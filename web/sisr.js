// sisr.js - the .sisr decoder in WebAssembly (sisr.wasm, made by `make web`), as an ES module
// for browsers and node, no bundler needed:
//
//   import * as sisr from './sisr.js';
//   await sisr.init();                         // loads ./sisr.wasm beside this file (or pass
//                                              // a URL, bytes or a WebAssembly.Module)
//   const { skeleton, frameTime, frames } = sisr.decode(bytes);   // bytes: a Uint8Array
//   const part = sisr.decodeRange(bytes, 100, 50);                // frames 100..149 only
//   sisr.listClips(bytes);                     // an archive's clips: [{name, frames, ...}]
//   sisr.decode(bytes, { clip: 'walk/01.bvh' });                  // one clip of an archive
//
// frames is a Float32Array of frameCount x channels values in the file's channel order (the
// numbers unsisrz writes, each rounded to float32; angles in degrees).  skeleton is
// {frameTime, channels, nodes: [{name, parent, endSite, offset: [x, y, z], firstChannel,
// channels: ['Xposition', ...]}]}.  Errors throw SISRError, whose `kind` is the C decoder's
// error class ('corrupt', 'truncated', 'unsupported', 'format' for not a .sisr file, ...).

let wasm = null; // the instance's exports

const KINDS = {
  '-1': 'generic', '-2': 'io', '-3': 'nomem', '-4': 'param', '-5': 'bvh-syntax',
  '-6': 'bvh-value', '-7': 'format', '-8': 'unsupported', '-9': 'corrupt', '-10': 'truncated',
  '-11': 'memlimit', '-12': 'limit', '-13': 'interrupted', '-14': 'dictionary',
};

export class SISRError extends Error {
  constructor(code, message) {
    super(message);
    this.name = 'SISRError';
    this.code = code; // the sisr_error value of include/sisr.h
    this.kind = KINDS[code] || 'generic';
  }
}

// ---------------------------------------------------------------- loading the module

function wasiImports(getMemory) {
  // The decoder writes nothing to files; these three are what wasi-libc's stdio links.
  const EBADF = 8, ESPIPE = 70;
  return {
    wasi_snapshot_preview1: {
      fd_write(fd, iovs, n, nwritten) {
        const mem = new DataView(getMemory().buffer);
        let total = 0, text = '';
        for (let i = 0; i < n; i++) {
          const p = mem.getUint32(iovs + 8 * i, true), len = mem.getUint32(iovs + 8 * i + 4, true);
          text += new TextDecoder().decode(new Uint8Array(getMemory().buffer, p, len));
          total += len;
        }
        if (fd === 1 || fd === 2) (fd === 2 ? console.warn : console.log)(text.replace(/\n$/, ''));
        else return EBADF;
        mem.setUint32(nwritten, total, true);
        return 0;
      },
      fd_seek() { return ESPIPE; },
      fd_close() { return 0; },
    },
  };
}

/** Load the WebAssembly module once: source is a URL (default: sisr.wasm beside this
 * module), an ArrayBuffer or typed array of its bytes, or a WebAssembly.Module. */
let loading = null; // the promise of the first init(): later calls wait for the same one

export function init(source) {
  loading ??= load(source).catch((e) => { loading = null; throw e; });
  return loading;
}

async function load(source) {
  if (source === undefined) source = new URL('./sisr.wasm', import.meta.url);
  let module;
  if (source instanceof WebAssembly.Module) {
    module = source;
  } else {
    let bytes = source;
    if (typeof source === 'string' || source instanceof URL) {
      const url = new URL(source, import.meta.url);
      if (url.protocol === 'file:') {
        const fs = await import('node:fs/promises');
        bytes = await fs.readFile(url);
      } else {
        const r = await fetch(url);
        if (!r.ok) throw new Error(`sisr.js: ${url}: ${r.status} ${r.statusText}`);
        bytes = await r.arrayBuffer();
      }
    }
    module = await WebAssembly.compile(bytes);
  }
  let memory = null;
  const instance = await WebAssembly.instantiate(module, wasiImports(() => memory));
  memory = instance.exports.memory;
  instance.exports._initialize();
  wasm = instance.exports;
}

function need() {
  if (!wasm) throw new Error('sisr.js: call and await init() first');
  return wasm;
}

export function version() { return cstring(need().sw_version()); }

// ---------------------------------------------------------------- memory helpers

function cstring(p) {
  if (!p) return '';
  const m = new Uint8Array(wasm.memory.buffer);
  let e = p;
  while (m[e]) e++;
  return new TextDecoder().decode(m.subarray(p, e));
}

function takeString(p) { // a malloc'ed string: read, then free
  const s = cstring(p);
  wasm.sw_free(p);
  return s;
}

function withCString(s, fn) {
  const b = new TextEncoder().encode(s);
  const p = alloc(b.length + 1);
  new Uint8Array(wasm.memory.buffer).set(b, p);
  new Uint8Array(wasm.memory.buffer)[p + b.length] = 0;
  try { return fn(p); } finally { wasm.sw_free(p); }
}

function int32At(p) { return new Int32Array(wasm.memory.buffer, p, 1)[0]; }

// wasm32's memory is at most 4 GiB and size_t 32 bits: refuse what cannot fit, and a failed
// malloc, before anything is written
function alloc(n) {
  if (!(n >= 0 && n <= 0x7fffffff)) fail(-12, `${n} bytes do not fit in the decoder's memory`);
  const p = wasm.sw_alloc(n);
  if (!p) fail(-3, `out of memory (${n} bytes)`);
  return p;
}

function json(p) { // a malloc'ed JSON text, or NULL: out of memory
  if (!p) fail(-3, 'out of memory');
  return JSON.parse(takeString(p));
}

function frameNumber(x, what) {
  if (!Number.isSafeInteger(x) || x < 0) fail(-4, `${what} ${x}: not a whole number from 0`);
  return x;
}

function fail(code, message) {
  throw new SISRError(code, message || cstring(wasm.sw_error_name(code)));
}

// ---------------------------------------------------------------- an open file

/** An open .sisr file (an archive, or a one-clip file as an archive of one clip).  Holds a
 * copy of the bytes in wasm memory until close(). */
export class SISRFile {
  constructor(bytes) {
    const w = need();
    const u8 = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
    this.size = u8.length;
    this._players = new Map();
    this._buf = alloc(u8.length);
    new Uint8Array(w.memory.buffer).set(u8, this._buf);
    const rc = w.sw_alloc(4);
    this._h = rc ? w.sw_open(this._buf, u8.length, rc) : 0;
    const code = rc ? int32At(rc) : -3;
    w.sw_free(rc);
    if (!this._h) {
      const msg = cstring(w.sw_open_message());
      w.sw_free(this._buf);
      fail(code, msg);
    }
    try {
      this.clips = json(w.sw_list_json(this._h));
      this.indexed = !!w.sw_indexed(this._h);
    } catch (e) { this.close(); throw e; }
  }

  _open() {
    if (!this._h) fail(-4, 'the file is closed');
  }

  /** The index of a clip given by index or name (an archive path). */
  clipIndex(clip = 0) {
    this._open();
    if (typeof clip === 'number') {
      if (!(Number.isInteger(clip) && clip >= 0 && clip < this.clips.length)) fail(-4, `no clip ${clip}: the file has ${this.clips.length}`);
      return clip;
    }
    const i = withCString(clip, (p) => wasm.sw_find(this._h, p));
    if (i < 0) fail(-4, `no clip named ${clip}`);
    return i;
  }

  _call(fn) { // fn(rcPointer) -> result; throws on a nonzero code
    const rc = alloc(4);
    try {
      const r = fn(rc);
      const code = int32At(rc);
      if (code) fail(code, cstring(wasm.sw_message(this._h)));
      return r;
    } finally { wasm.sw_free(rc); }
  }

  /** The clip's header as `unsisrz -lv` shows it: frames, joints, channels, sizes, bounds. */
  info(clip = 0) {
    const i = this.clipIndex(clip);
    return json(this._call((rc) => wasm.sw_info_json(this._h, i, rc)));
  }

  _player(i) { // clip i's player, opened on first use and kept until close()
    let p = this._players.get(i);
    if (!p) {
      p = this._call((rc) => wasm.sw_player_open(this._h, i, rc));
      this._players.set(i, p);
    }
    return p;
  }

  /** The clip's hierarchy: {frameTime, channels, nodes: [...]}. */
  skeleton(clip = 0) {
    return json(wasm.sw_skeleton_json(this._player(this.clipIndex(clip))));
  }

  _range(i, first, count) {
    const n = this.clips[i].frames;
    frameNumber(first, 'first frame');
    if (count === undefined || count === null) count = n - first;
    frameNumber(count, 'frame count');
    if (first + count > n) {
      fail(-4, `frames ${first}..${first + count}: the clip has ${n}`);
    }
    return count;
  }

  /** Frames [first, first + count) of a clip as a Float32Array (count x channels); only the
   * blocks holding them are decoded.  layout: 'channels' (default), 'local_qt' (per joint a
   * quaternion x, y, z, w and a translation) or 'world' (per node its world position). */
  frames(clip = 0, first = 0, count = undefined, layout = 'channels') {
    const i = this.clipIndex(clip);
    count = this._range(i, first, count);
    const L = { channels: 0, local_qt: 1, world: 2 }[layout];
    if (L === undefined) fail(-4, `unknown layout ${layout}`);
    if (L === 0) {
      const C = this.clips[i].channels;
      const out = alloc(count * C * 4);
      try {
        if (count) {
          const r = wasm.sw_decode_frames(this._h, i, first, count, out);
          if (r) fail(r, cstring(wasm.sw_message(this._h)));
        }
        return new Float32Array(wasm.memory.buffer, out, count * C).slice();
      } finally { wasm.sw_free(out); }
    }
    const p = this._player(i);
    const per = wasm.sw_player_layout_size(p, L);
    const out = alloc(count * per * 4);
    try {
      const r = wasm.sw_player_frames_into(p, first, count, L, out);
      if (r) fail(r, cstring(wasm.sw_player_message(p)));
      return new Float32Array(wasm.memory.buffer, out, count * per).slice();
    } finally { wasm.sw_free(out); }
  }

  /** The clip (or frames [first, first + count) of it) as the BVH text unsisrz writes. */
  text(clip = 0, first = 0, count = 0) {
    const i = this.clipIndex(clip);
    frameNumber(first, 'first frame');
    frameNumber(count, 'frame count');
    const len = alloc(4);
    try {
      const p = this._call((rc) => wasm.sw_decode_text(this._h, i, first, count, len, rc));
      const n = new Uint32Array(wasm.memory.buffer, len, 1)[0];
      const s = new TextDecoder().decode(new Uint8Array(wasm.memory.buffer, p, n));
      wasm.sw_free(p);
      return s;
    } finally { wasm.sw_free(len); }
  }

  close() {
    if (this._h) {
      for (const p of this._players.values()) wasm.sw_player_free(p);
      this._players.clear();
      wasm.sw_close(this._h);
      wasm.sw_free(this._buf);
      this._h = 0;
    }
  }
}

/** Open bytes (Uint8Array or ArrayBuffer) of a .sisr file; close() it when done. */
export function open(bytes) { return new SISRFile(bytes); }

/** The clips of a .sisr file: [{name, frames, channels, frameTime, originalSize,
 * compressedSize, outputSize}]. */
export function listClips(bytes) {
  const f = open(bytes);
  try { return f.clips; } finally { f.close(); }
}

/** A clip decoded: {name, skeleton, frameTime, frameCount, channels, frames, info}.
 * options: clip (index or name; default the first), first, count (default: to the end),
 * layout ('channels', 'local_qt', 'world'). */
export function decode(bytes, options = {}) {
  const f = open(bytes);
  try {
    const i = f.clipIndex(options.clip ?? 0);
    const first = options.first ?? 0;
    const count = options.count ?? f.clips[i].frames - first;
    const frames = f.frames(i, first, count, options.layout ?? 'channels');
    const skeleton = f.skeleton(i);
    return {
      name: f.clips[i].name, skeleton, frameTime: skeleton.frameTime, frameCount: count,
      channels: f.clips[i].channels, first, frames,
      info: f.info(i),
    };
  } finally { f.close(); }
}

/** Frames [first, first + count) of a clip (options as decode's). */
export function decodeRange(bytes, first, count, options = {}) {
  return decode(bytes, { ...options, first, count });
}
