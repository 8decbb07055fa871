#!/usr/bin/env python3
"""make.py - regenerate the conformance files of tests/conformance (developers only: the
files are committed, and `make test` does not run this).

    python3 tests/conformance/make.py [SISRZ]      (default ./sisrz, run from the top)

Every file is made from the project's own sample clips (corpus/bvh), cut to a few frames,
by the encoder, and for the bad and unsupported ones by byte surgery after which every
section CRC is recomputed: a decoder must find the damage by its consistency checks, not by
a checksum.  README.md in this folder says what each file exercises and what a decoder must
do with it; tests/cli/test_conformance.sh checks that unsisrz does exactly that.
"""
import math
import os, struct, subprocess, sys, tempfile, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(os.path.dirname(HERE))
SISRZ = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(TOP, 'sisrz'))

# ----------------------------------------------------------------- the container (SPEC 2-5)

def crc(b):
    return zlib.crc32(bytes(b)) & 0xFFFFFFFF

def fix_crcs(b):
    """Recompute the file header CRC and every section's header and payload CRC."""
    b = bytearray(b)
    struct.pack_into('<I', b, 12, crc(b[0:12]))
    p = 16
    while p + 16 <= len(b):
        struct.pack_into('<I', b, p + 8, crc(b[p:p + 8]))
        n = struct.unpack_from('<I', b, p + 4)[0]
        if p + 16 + n > len(b):
            break
        struct.pack_into('<I', b, p + 12 + n, crc(b[p + 12:p + 12 + n]))
        p += 16 + n
    return bytes(b)

def sections(b):
    """[(offset, type, payload length)] of a file's sections."""
    out, p = [], 16
    while p + 16 <= len(b):
        n = struct.unpack_from('<I', b, p + 4)[0]
        out.append((p, b[p], n))
        p += 16 + n
    return out

def section(b, kind, k=0):
    return [s for s in sections(b) if s[1] == kind][k]

def varint(b, p):
    v = s = 0
    while True:
        c = b[p]; p += 1
        v |= (c & 0x7F) << s; s += 7
        if not c & 0x80:
            return v, p

def put_varint(v):
    o = bytearray()
    while v >= 0x80:
        o.append((v & 0x7F) | 0x80); v >>= 7
    o.append(v)
    return bytes(o)

def patch(b, start, end, new):
    """b with bytes [start, end) of one section's payload replaced by new: that section's
    length follows, and if it is the CLIP, so do the offsets after it (the first block's
    delta in CLIP_END and END's offset of the CLIP_END); CRCs are left to fix_crcs."""
    sec = [s for s in sections(b) if s[0] + 12 <= start <= s[0] + 12 + s[2]][0]
    grow = len(new) - (end - start)
    b = bytearray(b[:start] + new + b[end:])
    struct.pack_into('<I', b, sec[0] + 4, sec[2] + grow)
    if sec[1] == 1 and grow:
        e = clip_end_fields(b)
        q, r = e['blocks'][0]
        b = bytearray(b[:q] + put_varint(varint(b, q)[0] + grow) + b[r:])
        ce = section(b, 3)
        struct.pack_into('<I', b, ce[0] + 4, ce[2] + (len(put_varint(varint(b, q)[0])) - (r - q)))
        end_off = sections(b)[-1][0]
        struct.pack_into('<Q', b, end_off + 12, section(b, 3)[0])
    return bytes(b)

def clip_fields(b):
    """Absolute offsets of the CLIP fields a file here changes."""
    p0 = section(b, 1)[0] + 12
    f = {'frames': p0, 'flags': p0 + 8}
    p = p0 + 10 + (1 if b[p0 + 8] & 0x80 else 0)  # frames, flags, flags2 (FLAGS2), method
    _, p = varint(b, p); p += 4
    n, p = varint(b, p); p += n
    f['ftt'] = p
    n, p = varint(b, p); f['ftt_end'] = p + n; p += n
    _, p = varint(b, p); _, p = varint(b, p); p += 16
    f['mean'] = p  # flag TRANSFORM: the mean error aimed at (f64)
    if b[p0 + 8] & 0x40:
        p += 8
    _, p = varint(b, p)
    k = b[p]; p += 1
    f['classes'] = [p + 17 * i for i in range(k)]
    return f

def fk_fields(b):
    """Flag FK: offsets of the units byte and of the channel table (L varint .. frame end)."""
    p0 = section(b, 1)[0] + 12
    assert b[p0 + 8] & 0x20
    p = p0 + 10 + (1 if b[p0 + 8] & 0x80 else 0)
    _, p = varint(b, p); p += 4
    n, p = varint(b, p); p += n
    n, p = varint(b, p); p += n
    _, p = varint(b, p); _, p = varint(b, p); p += 16
    f = {'units': p + 16}
    p += 17
    f['C'], p = varint(b, p)
    f['table'] = p
    f['L'], q = varint(b, p)
    n, q = varint(b, q)
    f['table_end'] = q + n
    f['frame'] = bytes(b[q:q + n])
    return f

def zstd(data, decompress=False):
    """The zstd command line (Python has no zstd module here): one frame with its size."""
    with tempfile.TemporaryDirectory() as d:
        src, out = os.path.join(d, 'in'), os.path.join(d, 'out')
        open(src, 'wb').write(data)
        subprocess.run(['zstd', '-q', '-d' if decompress else '-19', '-f', src, '-o', out], check=True)
        return open(out, 'rb').read()

def with_fk_table(b, change):
    """b with its FK channel table decompressed, changed by change(bytearray), recompressed."""
    f = fk_fields(b)
    t = bytearray(zstd(f['frame'], decompress=True))
    change(t)
    z = zstd(bytes(t))
    return fix_crcs(patch(b, f['table'], f['table_end'], put_varint(len(t)) + put_varint(len(z)) + z))

def clip_end_fields(b):
    """Offsets in the CLIP_END: each block's offset delta varint, then frames, sizes."""
    s = section(b, 3)
    p = s[0] + 12
    nb, p = varint(b, p)
    f = {'blocks': []}
    for _ in range(nb):
        _, p = varint(b, p)
        q = p
        _, p = varint(b, p)
        f['blocks'].append((q, p))
        p += 4
    f['frames'] = p
    _, p = varint(b, p)
    f['original'] = p
    _, p = varint(b, p)
    f['output'] = p
    _, f['output_end'] = varint(b, p)
    return f

# ----------------------------------------------------------------- making the files

def run(*args, stdin=None):
    r = subprocess.run([SISRZ] + list(args), input=stdin, capture_output=True)
    if r.returncode not in (0, 2):
        sys.exit('make.py: sisrz %s: %s' % (' '.join(args), r.stderr.decode()))
    return r.stdout

def cut(path, frames):
    """The clip at path with only its first `frames` frames (one frame per line)."""
    text = open(path, 'rb').read().decode()
    head, motion = text.split('MOTION', 1)
    lines = motion.split('\n')
    body = [l for l in lines[3:] if l.strip()][:frames]
    return (head + 'MOTION\nFrames: %d\n%s\n' % (frames, lines[2].strip()) + '\n'.join(body) + '\n').encode()

def padded(bvh, k):
    """bvh with every motion value that has a point padded by k zeros, and the first frame's
    every third value an integer (1000 times it, no point): flag ZEROS (SPEC.md 6.7)."""
    head, motion = bvh.decode().split('MOTION', 1)
    lines = motion.split('\n')
    out = []
    for j, l in enumerate(lines[3:]):
        vals = l.split()
        for i, v in enumerate(vals):
            if j == 0 and i % 3 == 2:
                vals[i] = '%d' % int(1000 * float(v))
            elif '.' in v:
                vals[i] = v + '0' * k
        out.append(' '.join(vals))
    return (head + 'MOTION' + '\n'.join(lines[:3]) + '\n' + '\n'.join(out)).encode()

def write(name, data):
    path = os.path.join(HERE, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    open(path, 'wb').write(data)

def good(name, bvh, *opts):
    """A file the encoder writes, with the BVH the decoder must write from it.  The range
    coder's blocks unless opts ask for --playback (the default since sisr 0.7), so that a file
    keeps the coding its name says."""
    if '--playback' not in opts:
        opts = ('--no-playback',) + opts
    with tempfile.TemporaryDirectory() as d:
        src, out = os.path.join(d, 'clip.bvh'), os.path.join(d, 'clip.sisr')
        open(src, 'wb').write(bvh)
        run('-q', '-o', out, *opts, src)  # a seekable output: FRAMES_EXACT is set
        data = open(out, 'rb').read()
    write('good/' + name + '.sisr', data)
    with tempfile.NamedTemporaryFile(suffix='.sisr') as t:
        t.write(data); t.flush()
        r = subprocess.run([SISRZ, '-d', '-c', t.name], capture_output=True)
    write('good/' + name + '.bvh', r.stdout)
    return data

def channels(bvh):
    """C: the channels of a BVH text."""
    head = bvh.decode().split('MOTION', 1)[0].split()
    return sum(int(head[i + 1]) for i, w in enumerate(head) if w == 'CHANNELS')

def svarint_skip(b, p):
    return varint(b, p)[1]

def playback_layout(b, C, fk=False, k=0):
    """Absolute offsets in block k of a PLAYBACK file (SPEC.md 6.12): its first table's smax
    byte and its rANS data."""
    p = section(b, 2, k)[0] + 12
    _, p = varint(b, p)
    n, p = varint(b, p)
    if fk:
        p += 1
    events = p
    E, p = varint(b, p)
    for _ in range(E):
        _, p = varint(b, p); _, p = varint(b, p)
        what = b[p]; p += 1
        for j in range(3):
            if what & (2 << j):
                p = svarint_skip(b, p)
    modes = []
    for c in range(0, C, 2):
        modes += [b[p] & 15, b[p] >> 4]; p += 1
    for c in range(C):
        if modes[c] == 0:
            p = svarint_skip(b, p)
    out = {'tables': p, 'events': events}
    for x in range(70):
        sm = b[p]; p += 1
        if 2 <= sm <= 126:
            p += 2
        elif sm >= 130:
            for _ in range(sm - 129):
                _, p = varint(b, p)
    R, p = varint(b, p)
    out['rans'] = p
    out['rans_len'] = R
    return out

def wrap_clip():
    """40 frames of a hip and a spine whose angles wrap through +-180 and flip to the twin
    triple: the branch state changes (SPEC.md 6.4; events of 6.12)."""
    head = ('HIERARCHY\nROOT Hips\n{\n\tOFFSET 0.00 0.00 0.00\n\tCHANNELS 6 Xposition Yposition '
            'Zposition Zrotation Xrotation Yrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0.00 5.00 0.00\n'
            '\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0.00 5.00 '
            '0.00\n\t\t}\n\t}\n}\nMOTION\nFrames: 40\nFrame Time: 0.0333333\n')
    rows = []
    for i in range(40):
        t = i / 30
        v = [3 * math.sin(t), 90 + math.sin(2 * t), 0.5 * t, 30 * math.sin(t + 1), 170 * math.cos(0.7 * t),
             -20 * t, 5 * math.sin(3 * t), 60 * math.cos(t), 179.5 + 2 * math.sin(4 * t)]
        v = [(x + 180) % 360 - 180 for x in v[:3]] + [((x + 180) % 360) - 180 for x in v[3:]]
        if 10 <= i < 20:  # the spine's twin triple (a + 180, 180 - b, c + 180), wrapped
            a, b, c = v[6:9]
            v[6:9] = [((a + 360) % 360) - 180, 180 - b, ((c + 360) % 360) - 180]
        rows.append(' '.join('%.4f' % x for x in v))
    return (head + '\n'.join(rows) + '\n').encode()

def main():
    run_bvh = cut(os.path.join(TOP, 'corpus/bvh/run.bvh'), 40)
    walk_bvh = cut(os.path.join(TOP, 'corpus/bvh/walk.bvh'), 24)
    lossy = good('lossy', run_bvh)
    lossless = good('lossless-b16', run_bvh, '--lossless', '--block-frames', '16')
    blocks = good('lossy-b16', run_bvh, '--block-frames', '16')
    good('model', walk_bvh, '--method', 'sisr')
    good('crlf', run_bvh.replace(b'\n', b'\r\n'))
    good('cr-only', run_bvh.replace(b'\n', b'\r'))
    fk = good('fk', run_bvh, '--max-fk-error', '1cm')
    good('fk-model-b16', walk_bvh, '--max-fk-error', '2', '--method', 'sisr', '--block-frames', '16')
    tf = good('transform', run_bvh, '--mean-error', '0.25', '--max-error', '0.8')
    good('transform-b16', walk_bvh, '--mean-error', '0.1', '--block-frames', '16')
    good('transform-model', walk_bvh, '--mean-error', '0.25', '--method', 'sisr')
    # flags TRANSFORM and FK (sisr 0.5): a mean target under a world-space bound, blocks coded
    # by the transform and by the predictive coder, with the model in some
    tfk = good('transform-fk', run_bvh, '--mean-error', '0.1', '--max-fk-error', '1cm')
    good('transform-fk-model-b16', walk_bvh, '--mean-error', '0.25', '--max-fk-error', '1',
         '--method', 'sisr', '--block-frames', '16')
    # flag ZEROS (sisr 0.6): values padded by two zeros past their decimals, some integers
    zeros = good('lossless-zeros-b16', padded(run_bvh, 2), '--lossless', '--block-frames', '16')
    for name in ('archive', 'archive-vocab'):
        with tempfile.TemporaryDirectory() as d:
            for n, t in (('a.bvh', run_bvh), ('b.bvh', walk_bvh)):
                open(os.path.join(d, n), 'wb').write(t)
            subprocess.run([SISRZ, '-q', '--no-playback', '-o', os.path.join(d, 'x.sisr'), 'a.bvh', 'b.bvh'],
                           cwd=d, check=True)
            write('good/%s.sisr' % name, open(os.path.join(d, 'x.sisr'), 'rb').read())
            for n in ('a.bvh', 'b.bvh'):
                r = subprocess.run([SISRZ, '-d', '-c', '--clip', n, os.path.join(d, 'x.sisr')],
                                   capture_output=True, check=True)
                write('good/%s.%s' % (name, n), r.stdout)
    # flags2 VOCAB (sisr 0.6): the prefix against the skeleton vocabulary (Appendix B)
    vocab = good('vocab', run_bvh)
    fv = clip_fields(vocab)['flags']
    assert vocab[fv] & 0x80 and vocab[fv + 1] == 0x02
    zv = good('vocab-zeros-b16', padded(run_bvh, 2), '--lossless', '--block-frames', '16')
    fz = clip_fields(zv)['flags']
    assert zv[fz] & 0x80 and zv[fz + 1] == 0x03
    b = bytearray(zv); b[fz + 1] = 0x01  # VOCAB cleared: the frame needs the vocabulary
    write('bad/vocab-cleared.sisr', fix_crcs(b))
    # the flags byte's rules come before flags2's: CRLF with CR (corrupt) and a reserved
    # flags2 bit (unsupported) together are corrupt
    b = bytearray(vocab); b[fv] |= 0x12; b[fv + 1] |= 0x80
    write('bad/clip-crlf-cr-before-flags2.sisr', fix_crcs(b))

    # flags2 PLAYBACK (sisr 0.7): blocks in the playback coding (SPEC.md 6.12), one block of
    # 40 frames; blocks of 16 under a world-space bound (the scale byte first); -9 blocks of
    # 16 of a clip with Euler wraps (branch events)
    pb = good('playback', run_bvh, '--playback')
    fp = clip_fields(pb)['flags']
    assert pb[fp] & 0x80 and pb[fp + 1] & 0x04
    good('playback-fk-b16', walk_bvh, '--playback', '--max-fk-error', '1', '--block-frames', '16')
    good('playback-9-b16', cut(os.path.join(TOP, 'corpus/bvh/jump.bvh'), 48), '--playback', '-9',
         '--block-frames', '16')
    good('playback-wraps-b16', wrap_clip(), '--playback', '--block-frames', '16')
    lay = playback_layout(pb, channels(run_bvh))
    b = bytearray(pb); struct.pack_into('<I', b, lay['rans'], 0x7FFFFF)  # below 2^23
    write('bad/playback-state-low.sisr', fix_crcs(b))
    b = bytearray(pb); b[lay['tables']] = 127
    write('bad/playback-smax-127.sisr', fix_crcs(b))
    b = bytearray(pb); q = lay['rans'] + lay['rans_len'] - 1; b[q] ^= 0x01
    write('bad/playback-rans-last-byte.sisr', fix_crcs(b))
    # two events on unit 0's first channel: k += 1, then k += 2^63 - 1 (a decoder adding them
    # unchecked overflows int64; found by review): corrupt, whatever follows
    ev = bytes([0x02, 0x00, 0x00, 0x02, 0x02, 0x01, 0x00, 0x02, 0xfe] + [0xff] * 8 + [0x01])
    b = bytearray(pb); q = lay['events']; b[q:q + len(ev)] = ev
    write('bad/playback-k-overflow.sisr', fix_crcs(b))

    # an unknown optional section of 1.2 MB after CLIP_END: skipped, even under a 1 MiB limit
    ce = section(lossy, 3)
    at = ce[0] + 16 + ce[2]
    payload = bytes(1200000)
    hdr = struct.pack('<BBHI', 0x40, 1, 0, len(payload))
    opt = hdr + struct.pack('<I', crc(hdr)) + payload + struct.pack('<I', crc(payload))
    write('good/optional-section.sisr', lossy[:at] + opt + lossy[at:])

    # ---- bad: consistency checks past valid CRCs
    f = clip_fields(lossy)
    b = bytearray(lossy)
    b[f['classes'][0]] = 9                                  # 9 decimals ...
    struct.pack_into('<d', b, f['classes'][0] + 9, 9.9e8)   # ... of steps of 9.9e8
    write('bad/lossy-value-out-of-range.sisr', fix_crcs(b))

    ftt = put_varint(len(b'0.0333333\nHIERARCHY')) + b'0.0333333\nHIERARCHY'
    write('bad/frame-time-not-a-number.sisr', fix_crcs(patch(lossy, f['ftt'], f['ftt_end'], ftt)))

    b = bytearray(lossy)
    struct.pack_into('<Q', b, f['frames'], 10 ** 18)        # FRAMES_EXACT is set
    write('bad/clip-frames-1e18.sisr', fix_crcs(b))

    e = clip_end_fields(blocks)
    clip_off, clip_end_off = section(blocks, 1)[0], section(blocks, 3)[0]
    q, r = e['blocks'][0]
    def with_offset(off):
        # the first block's absolute offset (its delta) moved; the others follow by delta
        return fix_crcs(patch(blocks, q, r, put_varint(off)))
    write('bad/index-block-at-clip.sisr', with_offset(clip_off))
    # the last block pointing at the CLIP_END itself
    q2, r2 = e['blocks'][-1]
    prev = sum(varint(blocks, x[0])[0] for x in e['blocks'][:-1])
    write('bad/index-block-at-clip-end.sisr', fix_crcs(patch(blocks, q2, r2, put_varint(clip_end_off - prev))))
    write('bad/index-block-past-end.sisr', fix_crcs(patch(blocks, q2, r2, put_varint(len(blocks) * 4))))
    write('bad/index-output-size-2e63.sisr',
          fix_crcs(patch(blocks, e['output'], e['output_end'], put_varint(2 ** 63))))

    # flag FK: its units byte, its channel table (5.1), its LOSSLESS exclusion
    b = bytearray(fk); b[fk_fields(fk)['units']] = 2
    write('bad/fk-units-2.sisr', fix_crcs(b))
    def k_above_m(t):  # class 0: k = m + 1
        m = struct.unpack_from('<h', t, 4)[0]
        struct.pack_into('<h', t, 2, m + 1)
    write('bad/fk-class-k-above-m.sisr', with_fk_table(fk, k_above_m))
    def class_out_of_range(t):  # channel 0 names class K
        t[1 + 5 * t[0] + 1] = t[0]
    write('bad/fk-channel-class-out-of-range.sisr', with_fk_table(fk, class_out_of_range))
    def table_short(t):  # L one byte short of 1 + 5 K + 2 C
        del t[-1]
    write('bad/fk-table-length.sisr', with_fk_table(fk, table_short))
    b = bytearray(fk); b[clip_fields(lossy)['flags']] |= 0x01
    write('bad/fk-lossless.sisr', fix_crcs(b))

    # flag TRANSFORM (5.1, 5.2, 6.10): the block's step factor, levels and offset, the CLIP's
    # mean error, LOSSLESS and FK exclusions
    blk = section(tf, 2)[0] + 12
    _, p = varint(tf, blk); _, p = varint(tf, p)
    for name, at, val in (('transform-g-nan', p, struct.pack('<d', float('nan'))),
                          ('transform-g-zero', p, struct.pack('<d', 0.0)),
                          ('transform-levels-16', p + 8, bytes([16])),
                          ('transform-rho-64', p + 9, bytes([64])),
                          ('transform-mean-error-negative', clip_fields(tf)['mean'], struct.pack('<d', -0.25))):
        b = bytearray(tf); b[at:at + len(val)] = val
        write('bad/' + name + '.sisr', fix_crcs(b))
    b = bytearray(tf); b[clip_fields(tf)['flags']] |= 0x01
    write('bad/transform-lossless.sisr', fix_crcs(b))
    # ... checked at the flags byte, before the method (3: unsupported) that follows it
    b[clip_fields(tf)['flags'] + 1] = 3
    write('bad/transform-lossless-method-3.sisr', fix_crcs(b))
    # with FK too: the step factor follows the step scale byte (5.2)
    blk = section(tfk, 2)[0] + 12
    _, p = varint(tfk, blk); _, p = varint(tfk, p)
    b = bytearray(tfk); b[p + 1:p + 9] = struct.pack('<d', float('nan'))
    write('bad/transform-fk-g-nan.sisr', fix_crcs(b))

    # lossless: the coder runs out of data inside a channel's exponents (the decoder once
    # read the exponents it had not decoded): the first block's coded bytes cut short
    s = sections(lossless)[1]
    assert s[1] == 2
    p = s[0] + 12
    _, p = varint(lossless, p); _, p = varint(lossless, p)
    cutlen = (s[0] + 12 + s[2]) - (p + 40)
    b = lossless[:p + 40] + lossless[s[0] + 12 + s[2]:]
    b = bytearray(b)
    struct.pack_into('<I', b, s[0] + 4, s[2] - cutlen)
    b = fix_crcs(b)
    # the later index offsets are now wrong too: a decoder must stop at the first block
    write('bad/lossless-coder-runs-out.sisr', b)

    # the fuzzer's first find past the CRCs (fuzz/crashes/decode-crash-8cd5...): a lossless
    # block whose coder fails inside a channel's exponents
    crash = os.path.join(TOP, 'fuzz/crashes/decode-crash-8cd51688eadeffbc2787bd848521a517cc8b2845')
    write('bad/lossless-exponents-never-decoded.sisr', open(crash, 'rb').read())

    # truncated, and not .sisr at all
    write('bad/truncated.sisr', lossy[:len(lossy) // 2])
    write('bad/not-sisr.sisr', run_bvh[:200])

    # ---- unsupported: a reserved CLIP flag, a newer version, an unknown critical section
    b = bytearray(lossy); b[f['flags']] |= 0x80
    write('unsupported/clip-flag-reserved.sisr', fix_crcs(b))
    # flags2 (sisr 0.6): a reserved bit of it, and ZEROS in a lossy clip
    fz = clip_fields(zeros)['flags']
    assert zeros[fz] & 0x80 and zeros[fz + 1] & 0x01
    b = bytearray(zeros); b[fz + 1] |= 0x80
    write('unsupported/clip-flags2-reserved.sisr', fix_crcs(b))
    if lossy[f['flags']] & 0x80:  # the encoder's file has flags2 already (VOCAB)
        b = bytearray(lossy); b[f['flags'] + 1] |= 0x01
    else:
        b = bytearray(patch(lossy, f['flags'] + 1, f['flags'] + 1, b'\x01')); b[f['flags']] |= 0x80
    write('unsupported/clip-zeros-lossy.sisr', fix_crcs(b))
    # PLAYBACK in a lossless clip, with TRANSFORM, and with method auto (sisr 0.7)
    for name, src in (('lossless', lossless), ('transform', tf)):
        ff = clip_fields(src)['flags']
        assert src[ff] & 0x80
        b = bytearray(src); b[ff + 1] |= 0x04
        write('unsupported/playback-%s.sisr' % name, fix_crcs(b))
    b = bytearray(pb); b[fp + 2] = 0  # the method byte after flags2
    write('unsupported/playback-method-auto.sisr', fix_crcs(b))
    b = bytearray(lossy); b[8] = 2
    write('unsupported/version-2.sisr', fix_crcs(b))
    hdr = struct.pack('<BBHI', 0x41, 0, 0, 4)
    crit = hdr + struct.pack('<I', crc(hdr)) + b'abcd' + struct.pack('<I', crc(b'abcd'))
    ce = section(lossy, 3)
    at = ce[0] + 16 + ce[2]  # after CLIP_END: END still names it
    write('unsupported/critical-section.sisr', lossy[:at] + crit + lossy[at:])

if __name__ == '__main__':
    main()
