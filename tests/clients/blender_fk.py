# tests/clients/blender_fk.py - world positions of a decoded BVH file, as Blender's own BVH
# importer (io_anim_bvh) computes them, compared with those of the original file.
#
#   blender -b --factory-startup --python-exit-code 2 --python tests/clients/blender_fk.py -- \
#       ORIG.bvh STEP LABEL DECODED.bvh ROT_DEG POS_BOUND [LABEL DECODED.bvh ROT_DEG POS_BOUND ...]
#
# The original is imported once, then every decoded file (each with its own bounds: ROT_DEG is the
# maximum rotation error per channel in degrees, POS_BOUND the maximum position error per channel
# in file units, both as `sisrz -lv` reports them).  Frames 0, STEP, 2*STEP, ... and the last frame
# are evaluated (scene.frame_set, then armature.matrix_world @ pose_bone.head for every joint and
# @ pose_bone.tail for every joint that carries an End Site, i.e. the End Site position).
#
# Output, one line per decoded file (the driver tests/clients/run.sh reads these):
#   FKRESULT label=.. status=PASS|FAIL frames=.. checked=.. points=.. max_ratio=.. worst=POINT@FRAME
#            dev_worst=.. tol_worst=.. max_dev=.. tol_min=.. tol_max=.. import_s=.. time_s=.. notes=..
# max_ratio is the largest deviation/tolerance over all checked frames and points, worst the point
# and BVH frame (0-based) where it occurs, dev_worst/tol_worst the deviation and tolerance there,
# max_dev the largest deviation anywhere (in file units).
# Exit status: 0 all within tolerance, 1 a deviation above tolerance or a frame/skeleton mismatch,
# 2 an exception (e.g. the importer failed on a file) thanks to --python-exit-code 2.
#
# ROT_DEG "fk": a file made with --max-fk-error, POS_BOUND its world-space bound D (file units):
# the tolerance of every point is D + 1e-3.
#
# Tolerance (the same in three_fk.mjs; see tests/clients/README.md):
#   A rotation error of at most e radians on each of the n (<= 3) rotation channels of a joint A
#   changes A's rotation by an angle of at most n*e (the rotation angle is subadditive:
#   R(a+da)R(b+db)R(c+dc) differs from R(a)R(b)R(c) by at most |da|+|db|+|dc|), and a rotation by
#   theta about A moves a point at distance L from A by 2 sin(theta/2) L <= theta L.  A position
#   error of at most p on each of the m position channels of a joint moves everything below it by
#   at most m*p (rotations keep lengths).  Summing over the chain from the root to the point P:
#
#     tol(P) = sum over the joints A above P of  n_A * e * L(A -> P)
#            + sum over the joints J on the chain (P included) of  m_J * p
#            + 1e-3                                   (float32 in the readers, cm-scale data)
#
#   L(A -> P) is the length of the path of bones from A down to P (sum of the bone lengths), which
#   is >= the straight distance in every pose, so the bound holds for any pose.  A bone's length
#   is the length of its OFFSET (rest pose); for a joint with position channels it is the length
#   of the translation the reader applies in that frame.  Both are read off this reader's own
#   world positions of the original file: |X(child) - X(parent)| per frame, which is exactly the
#   OFFSET length for a joint without position channels (rotations keep lengths), and also covers
#   Blender's zero-length-bone tail fix-up.  With e = 0.1 deg a point 100 cm below a 3-channel
#   joint gets 3 * 0.001745 * 100 = 0.52 cm from that joint alone.
import builtins
import contextlib
import io
import math
import sys
import time

import bpy
from io_anim_bvh import import_bvh

# Debian's Blender 3.4.1 runs on Python 3.11, where open(..., 'rU') (import_bvh.py line 101)
# raises "ValueError: invalid mode: 'rU'".  Patch the importer module's open() only.
import_bvh.open = lambda f, m='r', *a, **k: builtins.open(f, m.replace('U', ''), *a, **k)


def parse_hierarchy(path):
    """Nodes of the HIERARCHY in depth-first file order: dicts with name (as Blender names the
    bone: tokens after ROOT/JOINT joined with '_'), parent index, end (End Site?), nrot, npos."""
    nodes, stack = [], []
    with builtins.open(path, 'r', newline=None) as fh:
        for line in fh:
            tok = line.split()
            if not tok:
                continue
            kw = tok[0].lower()
            if kw in ('root', 'joint'):
                nodes.append(dict(name='_'.join(tok[1:]), end=False, nrot=0, npos=0,
                                  parent=stack[-1] if stack else -1))
            elif kw == 'end':
                par = stack[-1]
                nodes.append(dict(name=nodes[par]['name'] + '/End', end=True, nrot=0, npos=0,
                                  parent=par))
            elif kw == '{':
                stack.append(len(nodes) - 1)
            elif kw == '}':
                stack.pop()
            elif kw == 'channels':
                ch = [c.lower() for c in tok[2:]]
                nodes[-1]['nrot'] = sum(c.endswith('rotation') for c in ch)
                nodes[-1]['npos'] = sum(c.endswith('position') for c in ch)
            elif kw == 'motion':
                break
    return nodes


def import_file(path):
    """Import with the operator's defaults; return (armature object, importer messages)."""
    before = set(bpy.data.objects)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        res = bpy.ops.import_anim.bvh(filepath=path)
    if 'FINISHED' not in res:
        raise RuntimeError('import_anim.bvh returned %r for %s' % (res, path))
    new = [o for o in bpy.data.objects if o not in before and o.type == 'ARMATURE']
    if len(new) != 1:
        raise RuntimeError('expected one new armature for %s, got %d' % (path, len(new)))
    # Messages other than the progress lines (e.g. "zero length bone found: X").
    msgs = []
    for ln in out.getvalue().replace('\r', '\n').split('\n'):
        s = ln.strip()
        if s and not s.startswith(('parsing bvh', 'importing to blender', 'Done in')) \
                and not s.replace('.', '').isdigit():
            msgs.append(s)
    return new[0], msgs


def frame_count(ob):
    act = ob.animation_data.action if ob.animation_data else None
    if act is None:
        return 0
    lo, hi = act.frame_range
    return int(round(hi - lo)) + 1


def positions(ob, nodes, frames):
    """positions[i][j] = world position (Vector) of point j at BVH frame frames[i]
    (BVH frame k = Blender frame 1 + k)."""
    scene = bpy.context.scene
    mw = ob.matrix_world
    pbs = [ob.pose.bones[(n['name'] if not n['end'] else nodes[n['parent']]['name'])[:63]]
           for n in nodes]
    ends = [n['end'] for n in nodes]
    out = []
    for f in frames:
        scene.frame_set(1 + f)
        out.append([mw @ (pb.tail if end else pb.head) for pb, end in zip(pbs, ends)])
    return out


def tolerance(nodes, xo, rot_rad, pos_bound):
    """tol[i][j] for frame i and point j (see the header), from the original's positions xo."""
    # Per point: the constant part (position channels) and the rotating ancestors.
    const, anc = [], []
    for j, n in enumerate(nodes):
        c = 1e-3 + (0 if n['end'] else n['npos'] * pos_bound)
        a, lst = n['parent'], []
        while a >= 0:
            c += nodes[a]['npos'] * pos_bound
            if nodes[a]['nrot']:
                lst.append((a, nodes[a]['nrot'] * rot_rad))
            a = nodes[a]['parent']
        const.append(c)
        anc.append(lst)
    tol = []
    for row in xo:
        depth = [0.0] * len(nodes)          # path length of bones from the root
        for j, n in enumerate(nodes):
            if n['parent'] >= 0:
                depth[j] = depth[n['parent']] + (row[j] - row[n['parent']]).length
        tol.append([const[j] + sum(w * (depth[j] - depth[a]) for a, w in anc[j])
                    for j in range(len(nodes))])
    return tol


def main():
    argv = sys.argv[sys.argv.index('--') + 1:]
    orig, step = argv[0], max(1, int(argv[1]))
    jobs = [argv[i:i + 4] for i in range(2, len(argv), 4)]
    nodes = parse_hierarchy(orig)

    t0 = time.time()
    print('FKSTAGE import original %s' % orig, flush=True)
    ob_o, msgs_o = import_file(orig)
    t_imp_o = time.time() - t0
    nfr = frame_count(ob_o)
    frames = list(range(0, nfr, step))
    if frames and frames[-1] != nfr - 1:
        frames.append(nfr - 1)
    xo = positions(ob_o, nodes, frames)
    t_orig = time.time() - t0
    print('FKINFO original frames=%d import_s=%.2f total_s=%.2f notes=%s'
          % (nfr, t_imp_o, t_orig, '|'.join(sorted(set(msgs_o))) or '-'), flush=True)

    failed = False
    for label, dec, rot_deg, pos_b in jobs:
        t1 = time.time()
        print('FKSTAGE import decoded %s %s' % (label, dec), flush=True)
        ob_d, msgs_d = import_file(dec)
        t_imp = time.time() - t1
        notes = sorted(set(msgs_d) - set(msgs_o))
        nodes_d = parse_hierarchy(dec)
        same_skel = [(n['name'], n['parent'], n['end']) for n in nodes] == \
                    [(n['name'], n['parent'], n['end']) for n in nodes_d]
        nfd = frame_count(ob_d)
        status = 'PASS'
        if not same_skel:
            notes.append('skeleton differs from the original')
            status = 'FAIL'
        if nfd != nfr:
            notes.append('Blender sees %d frames, original %d' % (nfd, nfr))
            status = 'FAIL'
        line = 'FKRESULT label=%s' % label
        if status == 'PASS':
            xd = positions(ob_d, nodes, frames)
            if rot_deg == 'fk':  # a world-space bound: every point within POS_BOUND
                tol = [[float(pos_b) + 1e-3] * len(nodes) for _ in frames]
            else:
                tol = tolerance(nodes, xo, math.radians(float(rot_deg)), float(pos_b))
            max_dev, best = 0.0, (-1.0, 0, 0, 0.0)
            for i in range(len(frames)):
                for j in range(len(nodes)):
                    d = (xd[i][j] - xo[i][j]).length
                    if not math.isfinite(d):
                        d = math.inf
                    max_dev = max(max_dev, d)
                    if d / tol[i][j] > best[0]:
                        best = (d / tol[i][j], i, j, tol[i][j])
            if best[0] > 1.0:
                status = 'FAIL'
            flat = [t for row in tol for t in row]
            line += (' status=%s frames=%d checked=%d points=%d max_ratio=%.4f worst=%s@%d'
                     ' dev_worst=%.4g tol_worst=%.4g max_dev=%.4g tol_min=%.4g tol_max=%.4g'
                     % (status, nfr, len(frames), len(nodes), best[0], nodes[best[2]]['name'],
                        frames[best[1]], best[0] * best[3], best[3], max_dev, min(flat),
                        max(flat)))
        else:
            line += ' status=FAIL frames=%d checked=0 points=%d' % (nfd, len(nodes))
        line += ' import_s=%.2f time_s=%.2f notes=%s' % (
            t_imp, time.time() - t1, ('|'.join(notes) or '-').replace(' ', '_'))
        print(line, flush=True)
        failed |= status != 'PASS'
        # Free the decoded armature before the next one.
        bpy.data.objects.remove(ob_d, do_unlink=True)
    sys.exit(1 if failed else 0)


main()
