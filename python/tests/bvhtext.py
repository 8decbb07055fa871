"""The tests' own BVH reading and kinematics, sharing nothing with libsisr or the package.

parse(text) reads the hierarchy (names, parents, offsets, channels) and the motion values;
euler_quaternion and world_positions follow the conventions of SPEC.md 10.1 written out
independently: a node's local transform is its OFFSET with each position channel in place
of its axis's component, then its rotation channels in the order listed (intrinsic, degrees).
"""

import numpy as np


def parse(text):
    words = text.split()
    nodes, stack, i = [], [], 0
    while i < len(words):
        w = words[i]
        if w in ("ROOT", "JOINT"):
            nodes.append({"name": words[i + 1], "parent": stack[-1] if stack else -1,
                          "end": False, "ch": []})
            i += 2
        elif w == "End":
            nodes.append({"name": "", "parent": stack[-1], "end": True, "ch": []})
            i += 2
        elif w == "{":
            stack.append(len(nodes) - 1)
            i += 1
        elif w == "}":
            stack.pop()
            i += 1
        elif w == "OFFSET":
            nodes[-1]["offset"] = [float(x) for x in words[i + 1:i + 4]]
            i += 4
        elif w == "CHANNELS":
            n = int(words[i + 1])
            nodes[-1]["ch"] = words[i + 2:i + 2 + n]
            i += 2 + n
        elif w == "MOTION":
            break
        else:
            i += 1
    assert words[i + 1] == "Frames:" and words[i + 3] == "Frame" and words[i + 4] == "Time:"
    frames = int(words[i + 2])
    nch = sum(len(n["ch"]) for n in nodes)
    vals = np.array([float(x) for x in words[i + 6:]], dtype=np.float64)
    assert vals.size == frames * nch, (vals.size, frames, nch)
    return nodes, vals.reshape(frames, nch)


def _axis_q(axis, deg):
    h = np.radians(deg) / 2
    q = np.zeros(deg.shape + (4,))
    q[..., 3] = np.cos(h)
    q[..., "XYZ".index(axis)] = np.sin(h)
    return q


def _qmul(a, b):
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def local_quaternions(nodes, values):
    """frames x joints x 4 (x, y, z, w), w >= 0: the product of the rotation channels'
    axis quaternions in the order listed."""
    out, col = [], 0
    for n in nodes:
        if n["end"]:
            continue
        q = np.zeros((values.shape[0], 4))
        q[:, 3] = 1
        for c in n["ch"]:
            if c.endswith("rotation"):
                q = _qmul(q, _axis_q(c[0], values[:, col]))
            col += 1
        out.append(np.where(q[:, 3:4] < 0, -q, q))
    return np.stack(out, axis=1)


def _rot_matrix(axis, deg):
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    m = np.zeros(deg.shape + (3, 3))
    i = "XYZ".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    m[..., i, i] = 1
    m[..., j, j] = c
    m[..., k, k] = c
    m[..., j, k] = -s
    m[..., k, j] = s
    return m


def world_positions(nodes, values):
    """frames x nodes x 3, by matrices (not quaternions): independent of the above too."""
    f = values.shape[0]
    pos = np.zeros((f, len(nodes), 3))
    rot = np.zeros((f, len(nodes), 3, 3))
    col = 0
    for i, n in enumerate(nodes):
        t = np.tile(np.array(n["offset"], dtype=np.float64), (f, 1))
        r = np.tile(np.eye(3), (f, 1, 1))
        for c in n["ch"]:
            if c.endswith("position"):
                t[:, "XYZ".index(c[0])] = values[:, col]
            else:
                r = r @ _rot_matrix(c[0], values[:, col])
            col += 1
        p = n["parent"]
        if p < 0:
            pos[:, i] = t
            rot[:, i] = r
        else:
            pos[:, i] = pos[:, p] + np.einsum("fij,fj->fi", rot[:, p], t)
            rot[:, i] = rot[:, p] @ r
    return pos
