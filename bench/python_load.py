#!/usr/bin/env python3
"""bench/python_load.py - time to get a long clip into numpy: sisr's Python package against
parsing the BVH text in Python (issue 18).

    SISR_LIBRARY=$PWD/libsisr.so PYTHONPATH=python /usr/bin/python3 bench/python_load.py \
        --clip ../shared/corpus clip (unpacked) --minutes 60 --out /tmp/pyload

Makes a clip of MINUTES minutes from a real one (its frames forward, then backward, and so on:
no jumps at the seams), writes it as BVH, compresses it with sisrz (default bound) into an
archive beside one other clip, then times, each the median of --rounds runs:
  sisr.channels       sisr.open(archive)[clip].channels(): float32 frames x channels
  sisr.world          .world_positions() of the same clip (forward kinematics in C)
  sisr.range          .channels() of one minute in the middle (only its blocks decoded)
  bvh.python          a minimal BVH reader in Python, the way common ones read MOTION: line by
                      line, float() per value, into a float64 array
  bvh.numpy           numpy.fromstring(sep=" ") over the MOTION text: one call, no Python
                      loop (slower than the line-by-line reader on long clips here: it
                      holds the whole text and parses with locale-aware strtod)
  unsisrz+numpy       what users did before the package: unsisrz -c to a file, then bvh.numpy
Prints a Markdown table (seconds and MB/s of BVH text) and writes it to OUT/python-load.md.
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

import sisr

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def make_long_bvh(src, minutes, out):
    text = open(src, newline="").read()
    head, motion = text.split("MOTION", 1)
    lines = motion.splitlines()
    ft = float(lines[2].split(":")[1])
    frames = [ln for ln in lines[3:] if ln.strip()]
    want = int(round(minutes * 60 / ft))
    seq, forward = [], True
    while len(seq) < want:
        seq.extend(frames if forward else frames[::-1])
        forward = not forward
    seq = seq[:want]
    with open(out, "w", newline="\n") as f:
        f.write(head.rstrip("\r\n").replace("\r\n", "\n") + "\nMOTION\n")
        f.write(f"Frames: {want}\nFrame Time: {lines[2].split(':')[1].strip()}\n")
        f.write("\n".join(seq))
        f.write("\n")
    return want


def python_reader(path):
    """A minimal BVH reader as common Python ones are written (line by line)."""
    with open(path) as f:
        for line in f:
            if line.startswith("MOTION"):
                break
        n = int(f.readline().split(":")[1])
        f.readline()  # Frame Time
        first = [float(x) for x in f.readline().split()]
        out = np.empty((n, len(first)))
        out[0] = first
        for i in range(1, n):
            out[i] = [float(x) for x in f.readline().split()]
    return out


def numpy_reader(path):
    with open(path) as f:
        text = f.read()
    body = text.split("Frame Time:", 1)[1].split("\n", 1)[1]
    return np.fromstring(body, sep=" ")


def timed(fn, rounds):
    ts = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        r = fn()
        ts.append(time.perf_counter() - t0)
        del r
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--clip", required=True)
    ap.add_argument("--other", default=os.path.join(TOP, "corpus", "bvh", "walk.bvh"))
    ap.add_argument("--minutes", type=float, default=60)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="/tmp/sisr-pyload")
    ap.add_argument("--sisrz", default=os.path.join(TOP, "sisrz"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    bvh = os.path.join(a.out, "long.bvh")
    frames = make_long_bvh(a.clip, a.minutes, bvh)
    size = os.path.getsize(bvh)
    arch = os.path.join(a.out, "long.sisr")
    if os.path.exists(arch):
        os.unlink(arch)
    shutil.copy(a.other, os.path.join(a.out, "other.bvh"))
    t0 = time.perf_counter()
    subprocess.run([a.sisrz, "-q", "-T", "2", "-o", arch, "long.bvh", "other.bvh"], cwd=a.out,
                   check=True)
    tc = time.perf_counter() - t0
    with sisr.open(arch) as ar:
        c = ar["long.bvh"]
        info = c.info
        mid = c.frames // 2
        minute = int(round(60 / c.frame_time))
        ref = c.channels()
        check = numpy_reader(bvh).reshape(ref.shape)
        err = np.abs(ref - check)[:, [("rotation" in n) for n in c.skeleton.channel_names]].max()
        rows = [
            ("sisr.channels", timed(lambda: c.channels(), a.rounds)),
            ("sisr.world", timed(lambda: c.world_positions(), a.rounds)),
            ("sisr.range (one minute)", timed(lambda: c.channels(mid, mid + minute), a.rounds)),
        ]
    out_bvh = os.path.join(a.out, "decoded.bvh")

    def unsisrz_numpy():
        with open(out_bvh, "wb") as f:
            subprocess.run([a.sisrz, "-q", "-d", "-c", "--clip", "long.bvh", arch], stdout=f,
                           check=True)
        return numpy_reader(out_bvh)

    rows += [
        ("bvh.numpy (fromstring)", timed(lambda: numpy_reader(bvh), a.rounds)),
        ("unsisrz -c + bvh.numpy", timed(unsisrz_numpy, a.rounds)),
        ("bvh.python (line by line)", timed(lambda: python_reader(bvh), max(1, a.rounds - 2))),
    ]
    base = dict(rows)["sisr.channels"]
    lines = [
        f"Clip: {os.path.basename(a.clip)} made {a.minutes:g} minutes long: {frames} frames x "
        f"{info.channels} channels, {size / 1e6:.1f} MB of BVH; in the archive "
        f"{info.compressed_size / 1e6:.2f} MB ({info.ratio:.0f}:1, max {info.max_error:g} deg, "
        f"sisrz -T 2 took {tc:.1f} s); largest rotation difference of the decoded "
        f"channels from the original {err:.3g} deg.",
        "",
        "| what | seconds (median of %d; the line-by-line reader: of %d) | MB/s of BVH text | "
        "time / sisr.channels |" % (a.rounds, max(1, a.rounds - 2)),
        "|---|---|---|---|",
    ]
    for name, t in rows:
        covered = size / a.minutes if "range" in name else size  # BVH bytes of what was read
        lines.append(f"| {name} | {t:.3f} | {covered / 1e6 / t:.0f} | {t / base:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(a.out, "python-load.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    sys.exit(main())
