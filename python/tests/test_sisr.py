"""The sisr Python package against unsisrz's output, the tests' own kinematics, and its
error paths.  Every comparison of decoded values is exact (float32 of the text's numbers)
unless a tolerance is named."""

import os
import re
import threading

import numpy as np
import pytest

import sisr
from bvhtext import local_quaternions, parse, world_positions
from conftest import SAMPLES, SISRZ, TOP, corpus_clips, sisrz

CLIPS = SAMPLES + corpus_clips()


def clip_id(p):
    return os.path.relpath(p, os.environ.get("SISR_CORPUS_DIR", TOP)) if "corpus/bvh" not in p \
        else os.path.basename(p)


@pytest.fixture(scope="module")
def coded(tmp_path_factory):
    """Each clip compressed by sisrz at the default bound, and unsisrz's text of it."""
    d = tmp_path_factory.mktemp("coded")
    out = {}
    for p in CLIPS:
        name = clip_id(p).replace("/", "_")
        s = d / (name + ".sisr")
        s.write_bytes(sisrz("-c", p))
        text = sisrz("-d", "-c", str(s)).decode()
        out[p] = (str(s), text)
    return out


@pytest.mark.parametrize("path", CLIPS, ids=clip_id)
def test_channels_equal_unsisrz(coded, path):
    s, text = coded[path]
    nodes, vals = parse(text)
    with sisr.open(s) as a:
        assert len(a) == 1 and not a.indexed
        c = a[0]
        got = c.channels()
        assert got.dtype == np.float32 and got.shape == vals.shape
        assert np.array_equal(got, vals.astype(np.float32))
        assert c.info.frames == vals.shape[0] and c.info.channels == vals.shape[1]
        sk = c.skeleton
        assert [n.name for n in sk.joints] == [n["name"] for n in nodes if not n["end"]]
        assert list(sk.parents) == [n["parent"] for n in nodes]
        assert np.allclose(sk.offsets, [n["offset"] for n in nodes], rtol=0, atol=1e-12)
        assert [list(n.channels) for n in sk.nodes] == [n["ch"] for n in nodes]
        assert len(sk.channel_names) == vals.shape[1]


@pytest.mark.parametrize("path", CLIPS, ids=clip_id)
def test_frame_ranges(coded, path, work):
    s, text = coded[path]
    with sisr.open(s) as a:
        c = a[0]
        full = c.channels()
        n = c.frames
        for start, stop in [(0, 1), (n - 1, n), (n // 3, min(n, n // 3 + 17)), (n // 2, None), (5, 5)]:
            stop_ = n if stop is None else min(stop, n)
            part = c.channels(start, stop)
            assert np.array_equal(part, full[start:stop_])
            if stop_ > start:
                c.decompress(work / "r.bvh", start, stop)
                assert np.array_equal(parse((work / "r.bvh").read_text())[1].astype(np.float32),
                                      full[start:stop_])
        for bad in [(-1, 3), (3, 2), (0, n + 1)]:
            with pytest.raises(sisr.SisrError) as e:
                c.channels(*bad)
            assert e.value.code == sisr.E_PARAM


@pytest.mark.parametrize("path", CLIPS, ids=clip_id)
def test_quaternions_and_fk(coded, path):
    s, text = coded[path]
    nodes, vals = parse(text)
    with sisr.open(s) as a:
        c = a[0]
        q = c.local_quaternions()
        ref = local_quaternions(nodes, vals.astype(np.float32).astype(np.float64))
        assert q.shape == ref.shape
        assert np.abs(np.linalg.norm(q, axis=-1) - 1).max() < 1e-5
        assert (q[..., 3] >= 0).all()
        # same rotation: |<q, ref>| = 1 (a w of 0 leaves the sign free)
        assert np.abs(np.abs((q * ref).sum(-1)) - 1).max() < 2e-5
        w = c.world_positions()
        refw = world_positions(nodes, vals.astype(np.float32).astype(np.float64))
        scale = max(1.0, np.abs(refw).max())
        assert w.shape == refw.shape
        assert np.abs(w - refw).max() < 2e-5 * scale
        t = c.local_translations(0, 2)
        assert t.shape == (2, len(c.skeleton.joints), 3)


def test_sample_interpolates(coded):
    s, _ = coded[SAMPLES[0]]
    with sisr.open(s) as a:
        c = a[0]
        ch = c.channels()
        ft = c.frame_time
        assert np.array_equal(c.sample(7 * ft), ch[7])
        mid = c.sample(7.5 * ft, "world")
        w = c.world_positions(7, 9)
        # the root moves linearly between frames
        assert np.allclose(mid[0], (w[0, 0] + w[1, 0]) / 2, atol=1e-4)
        assert c.sample(1e9).tolist() == ch[-1].tolist()
        with pytest.raises(sisr.SisrError):
            c.sample(0.0, "euler")


def test_archive(work):
    names = {}
    for p in SAMPLES:
        names["samples/" + os.path.basename(p)] = p
    n = sisr.compress_archive(names, work / "a.sisr", max_error=0.5)
    assert n == len(SAMPLES)
    singles = {}
    for k, p in names.items():
        sisr.compress(p, work / "one.sisr", max_error=0.5)
        with sisr.open(work / "one.sisr") as o:
            singles[k] = o[0].channels()
    with sisr.open(work / "a.sisr") as a:
        assert a.indexed and len(a) == len(SAMPLES)
        assert [c.name for c in a] == list(names)
        for k in names:
            assert k in a
            assert np.array_equal(a[k].channels(), singles[k])
            assert a[k].info.max_error == 0.5
        assert "nope.bvh" not in a
        with pytest.raises(KeyError):
            a["nope.bvh"]
        mid = a[list(names)[1]]
        assert np.array_equal(mid.channels(10, 20), singles[mid.name][10:20])
    # an archive sisrz made reads the same
    sisrz("-o", str(work / "b.sisr"), *[os.path.basename(p) for p in SAMPLES],
          cwd=os.path.join(TOP, "corpus", "bvh"))
    with sisr.open(work / "b.sisr") as b:
        assert sorted(c.name for c in b) == sorted(os.path.basename(p) for p in SAMPLES)
        for c in b:
            text = sisrz("-d", "-c", "--clip", c.name, str(work / "b.sisr")).decode()
            assert np.array_equal(c.channels(), parse(text)[1].astype(np.float32))
    sisr.decompress(work / "a.sisr", work / "x.bvh", clip="samples/run.bvh")
    assert (work / "x.bvh").read_bytes() == sisrz("-d", "-c", "--clip", "samples/run.bvh",
                                                  str(work / "a.sisr"))


@pytest.mark.parametrize("opts,check", [
    ({"max_error": 0.5}, "rot"),
    ({"max_fk_error": "1cm"}, "fk"),
    ({"lossless": True}, "bytes"),
    ({"level": 9}, "rot"),
    ({"max_error": 0.3, "max_pos_error": 0.05, "block_frames": 64}, "rot"),
    ({"max_fk_error": "5mm", "units": 1.0}, "fk"),
    ({"mean_error": 0.25}, "mean"),
    ({"playback": False, "threads": 2}, "rot"),
    ({"max_fk_error": 0.5}, "fk"),
], ids=["max_error", "max_fk_error", "lossless", "level9", "bounds_blocks", "fk_mm_units",
        "mean_error", "no_playback_threads", "fk_units"])
def test_compress_bounds(work, opts, check):
    src = SAMPLES[0]
    info = sisr.compress(src, work / "c.sisr", **opts)
    assert 0 < info.compressed_size <= os.path.getsize(work / "c.sisr")
    # the same bytes as sisrz writes to a file (seekable: FRAMES_EXACT, like the package)
    (work / "cli").mkdir()
    copy = work / "cli" / os.path.basename(src)  # the same name: it is stored
    copy.write_bytes(open(src, "rb").read())
    sisrz(*_cli(opts), "-k", str(copy))
    assert (work / "c.sisr").read_bytes() == open(str(copy)[:-4] + ".sisr", "rb").read()
    sisr.decompress(work / "c.sisr", work / "c.bvh")
    if check == "bytes":
        assert (work / "c.bvh").read_bytes() == open(src, "rb").read()
        return
    nodes, orig = parse(open(src).read())
    _, dec = parse((work / "c.bvh").read_text())
    if check == "mean":
        rot = np.array([c.endswith("rotation") for n in nodes for c in n["ch"]])
        assert abs(np.abs(dec - orig)[:, rot].mean() - opts["mean_error"]) <= 0.05 * opts["mean_error"]
        return
    if check == "rot":
        rot = np.array([c.endswith("rotation") for n in nodes for c in n["ch"]])
        assert np.abs(dec - orig)[:, rot].max() <= info.max_error + 1e-9
        assert np.abs(dec - orig)[:, ~rot].max() <= info.max_pos_error + 1e-9
    else:
        d = np.linalg.norm(world_positions(nodes, dec) - world_positions(nodes, orig), axis=-1)
        assert d.max() <= info.max_fk_error * (1 + 1e-6)


def _cli(opts):
    out = []
    for k, v in opts.items():
        if k == "lossless":
            out.append("--lossless")
        elif k == "level":
            out.append(f"-{v}")
        elif k == "playback":
            out.append("--playback" if v else "--no-playback")
        elif k == "threads":
            out.append(f"-T{v}")
        else:
            out.append(f"--{k.replace('_', '-')}={v}")
    return out


def test_compress_motion(work):
    m = sisr.read_bvh(SAMPLES[1])
    assert m.values.shape == (m.frames, m.skeleton.nchannels)
    m.values = m.values[::2].copy()  # every other frame
    info = sisr.compress(m, work / "m.sisr", max_error=0.25)
    assert info.frames == m.values.shape[0]
    with sisr.open(work / "m.sisr") as a:
        got = a[0].channels().astype(np.float64)
    rot = np.array(["rotation" in n for n in m.skeleton.channel_names])
    assert np.abs(got - m.values)[:, rot].max() <= 0.25 + 1e-5
    m.values = m.values[:, :3]
    with pytest.raises(sisr.SisrError) as e:
        sisr.compress(m, work / "bad.sisr")
    assert e.value.code == sisr.E_PARAM and not (work / "bad.sisr").exists()


# The section was inserted without moving the END record's offsets (make.py), so a reader
# that starts from the index (sisr_archive_open; unsisrz reads such a file front to back)
# finds the index inconsistent before it reaches the section.
THROUGH_THE_INDEX = {"unsupported/critical-section.sisr": sisr.E_CORRUPT}


def test_conformance_files(work):
    """Every good conformance file decodes to its BVH; every bad one raises its error class."""
    d = os.path.join(TOP, "tests", "conformance")
    codes = {"corrupt": sisr.E_CORRUPT, "truncated": sisr.E_TRUNCATED,
             "unsupported": sisr.E_UNSUPPORTED, "not sisr": sisr.E_FORMAT}
    rows = re.findall(r"^\| ((?:good|bad|unsupported)/[^ |]+\.sisr) \| ([a-z ]+) \| ([^|]*)\|",
                      open(os.path.join(d, "README.md")).read(), re.M)
    assert len(rows) > 30
    for f, expect, output in rows:
        path = os.path.join(d, f)
        if expect == "good":
            bvhs = output.split()
            with sisr.open(path) as a:
                assert len(a) == len(bvhs), f
                for c, b in zip(a, bvhs):
                    want = parse(open(os.path.join(d, b)).read())[1].astype(np.float32)
                    assert np.array_equal(c.channels(), want), f
            continue
        # the values (which check the compressed sections) and the text (which also checks
        # what only the text depends on, such as the index's output size): any error is of
        # the file's class, and writing the text always fails
        for values in (True, False):
            try:
                with sisr.open(path) as a:
                    for c in a:
                        if values:
                            c.info
                            c.channels()
                            c.world_positions()
                        else:
                            c.decompress(os.path.join(str(work), "out.bvh"))
            except sisr.SisrError as e:
                assert e.code in (codes[expect], THROUGH_THE_INDEX.get(f)), (f, e)
            else:
                assert values, f"{f}: decoded without an error, expected {expect}"
            assert not os.path.exists(os.path.join(str(work), "out.bvh")), f


def test_errors(work):
    with pytest.raises(sisr.SisrError) as e:
        sisr.open(work / "missing.sisr")
    assert e.value.code == sisr.E_IO and "missing.sisr" in str(e.value)
    good = sisrz("-c", SAMPLES[0])
    (work / "t.sisr").write_bytes(good[: len(good) // 2])
    with pytest.raises(sisr.SisrError) as e:
        with sisr.open(work / "t.sisr") as a:
            a[0].channels()
    assert e.value.code == sisr.E_TRUNCATED
    bad = bytearray(good)
    bad[len(bad) // 2] ^= 0x40
    (work / "c.sisr").write_bytes(bytes(bad))
    with pytest.raises(sisr.SisrError) as e:
        with sisr.open(work / "c.sisr") as a:
            a[0].channels()
    assert e.value.code == sisr.E_CORRUPT
    (work / "n.sisr").write_bytes(b"HIERARCHY\n" * 10)
    with pytest.raises(sisr.SisrError) as e:
        sisr.open(work / "n.sisr")
    assert e.value.code == sisr.E_FORMAT
    (work / "b.bvh").write_text("HIERARCHY\nROOT a\n{\n  OFFSET 0 0\n")
    with pytest.raises(sisr.SisrError) as e:
        sisr.compress(work / "b.bvh", work / "b.sisr")
    assert e.value.code == sisr.E_BVH_SYNTAX and re.search(r"b\.bvh:\d+:\d+: expected", str(e.value))
    assert not (work / "b.sisr").exists() and not [p for p in os.listdir(work) if p.startswith(".sisr-")]
    with pytest.raises(sisr.SisrError) as e:
        sisr.compress(SAMPLES[0], work / "p.sisr", max_error=-1)
    assert e.value.code == sisr.E_PARAM and not (work / "p.sisr").exists()
    # an existing output is left as it was when compression fails
    (work / "keep.sisr").write_bytes(b"old")
    with pytest.raises(sisr.SisrError):
        sisr.compress(work / "b.bvh", work / "keep.sisr")
    assert (work / "keep.sisr").read_bytes() == b"old"
    # a clip whose archive was closed raises, it does not crash
    (work / "ok.sisr").write_bytes(good)
    a = sisr.open(work / "ok.sisr")
    c = a[0]
    a.close()
    with pytest.raises(sisr.SisrError) as e:
        c.channels()
    assert e.value.code == sisr.E_PARAM


def test_dictionary(work):
    w, r, j = (os.path.join(TOP, "corpus", "bvh", f) for f in ("walk.bvh", "run.bvh", "jump.bvh"))
    sisrz("--train", w, r, j, "-o", str(work / "a.sisd"))
    sisrz("--train", r, "-o", str(work / "b.sisd"))
    (work / "m.sisr").write_bytes(sisrz("--method", "sisr", "-D", str(work / "a.sisd"), "-c", w))
    for d in (None, work / "b.sisd"):
        with pytest.raises(sisr.SisrError) as e:
            with sisr.open(work / "m.sisr", dictionary=d) as a:
                a[0].channels()
        assert e.value.code == sisr.E_DICTIONARY, d
    with sisr.open(work / "m.sisr", dictionary=work / "a.sisd") as a:
        want = parse(sisrz("-d", "-D", str(work / "a.sisd"), "-c", str(work / "m.sisr")).decode())[1]
        assert np.array_equal(a[0].channels(), want.astype(np.float32))
    info = sisr.compress(w, work / "m2.sisr", dictionary=(work / "a.sisd").read_bytes(),
                         max_error=0.5)
    assert info.frames > 0


def test_threads_share_nothing(coded):
    s, _ = coded[SAMPLES[0]]
    with sisr.open(s) as a:
        c = a[0]
        want = c.world_positions()
        got = [None] * 4
        errors = []

        def run(k):
            try:
                got[k] = c.world_positions() if k % 2 else a[0].local_quaternions()
            except Exception as e:  # pragma: no cover - reported below
                errors.append(e)

        ts = [threading.Thread(target=run, args=(k,)) for k in range(4)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        assert not errors
        assert np.array_equal(got[1], want) and np.array_equal(got[3], want)
        assert np.array_equal(got[0], got[2])


def _rss_kib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def test_no_leak_over_many_opens(coded):
    s, _ = coded[SAMPLES[0]]
    fds = len(os.listdir("/proc/self/fd"))

    def once():
        with sisr.open(s) as a:
            c = a[0]
            c.channels()
            c.world_positions(0, 10)
            c.skeleton

    for _ in range(50):
        once()
    before = _rss_kib()
    for _ in range(400):
        once()
    grown = _rss_kib() - before
    assert grown < 4096, f"RSS grew {grown} KiB over 400 opens"
    assert len(os.listdir("/proc/self/fd")) == fds


def test_close_while_other_threads_decode(coded):
    """Closing an archive while threads use its clips: their calls finish or raise
    SisrError (closed), never touch freed memory."""
    s, _ = coded[SAMPLES[0]]
    for _ in range(5):
        a = sisr.open(s)
        c = a[0]
        errors, stop = [], threading.Event()

        def run(k):
            while not stop.is_set():
                try:
                    c.world_positions(0, 50) if k else c.channels(0, 50)
                except sisr.SisrError as e:
                    if e.code != sisr.E_PARAM:
                        errors.append(e)
                    return

        ts = [threading.Thread(target=run, args=(k,)) for k in range(2)]
        for t in ts:
            t.start()
        a.close()
        stop.set()
        for t in ts:
            t.join()
        assert not errors


def test_output_mode_follows_umask(work):
    old = os.umask(0o027)
    os.umask(old)
    info = sisr.compress(SAMPLES[0], work / "m.sisr")
    assert info.frames > 0
    assert os.stat(work / "m.sisr").st_mode & 0o777 == 0o666 & ~old


def test_layouts_ranges_and_archive_inputs(coded, work):
    s, text = coded[SAMPLES[2]]
    nodes, vals = parse(text)
    with sisr.open(s) as a:
        c = a[0]
        lt = c.local_transforms(3, 9)
        assert lt.shape == (6, len(c.skeleton.joints), 7)
        assert np.array_equal(lt[:, :, :4], c.local_quaternions(3, 9))
        assert np.array_equal(lt[:, :, 4:], c.local_translations(3, 9))
        assert np.array_equal(c.sample(5 * c.frame_time, "local_qt"), lt[2])
        assert c.skeleton.text.startswith("HIERARCHY") and c.info.ratio > 1
        assert abs(c.info.duration - c.frames * c.frame_time) < 1e-12
        assert all(j.rotation_order in ("ZXY", "ZYX", "XYZ", "YXZ", "XZY", "YZX", "") for j in c.skeleton.nodes)
    sisr.decompress(s, work / "r.bvh", start=10, stop=30)
    assert np.array_equal(parse((work / "r.bvh").read_text())[1], vals[10:30])
    # an archive from a list of paths (stored under their file names), from a Motion, with a
    # dictionary embedded
    m = sisr.read_bvh(SAMPLES[0])
    n = sisr.compress_archive({"m/edited.bvh": m, "plain.bvh": SAMPLES[1]}, work / "mix.sisr",
                              max_error=0.5)
    assert n == 2
    with sisr.open(work / "mix.sisr") as a:
        assert [c.name for c in a] == ["m/edited.bvh", "plain.bvh"]
        rot = np.array(["rotation" in x for x in m.skeleton.channel_names])
        assert np.abs(a["m/edited.bvh"].channels().astype(np.float64) - m.values)[:, rot].max() <= 0.5 + 1e-5
    assert sisr.compress_archive(SAMPLES[:2], work / "list.sisr") == 2
    with sisr.open(work / "list.sisr") as a:
        assert [c.name for c in a] == [os.path.basename(p) for p in SAMPLES[:2]]
    sisrz("--train", *SAMPLES[:3], "-o", str(work / "d.sisd"))
    sisr.compress_archive(SAMPLES[:2], work / "dict.sisr", dictionary=work / "d.sisd")
    with sisr.open(work / "dict.sisr") as a:  # the dictionary travels with the archive
        assert a[1].channels().shape[0] == a[1].frames
    with pytest.raises(TypeError):  # an unknown option, refused before anything is written
        sisr.compress_archive(SAMPLES[:1], work / "x.sisr", colour="red")
    assert not (work / "x.sisr").exists()
