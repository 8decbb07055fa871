"""Writing .sisr files (compress, archives) and BVH files (decompress), and BVH in memory."""

from __future__ import annotations

import ctypes
import os
import re
import tempfile
from typing import Iterable, Mapping, Optional, Union

import numpy as np

from . import _lib
from ._archive import ClipInfo, PathLike, _read_bytes, _write_atomically
from ._archive import open as open_archive
from ._errors import E_IO, E_PARAM, CFile, SisrError, check, text
from ._lib import lib
from ._skeleton import Skeleton


class Motion:
    """A clip as numbers: ``skeleton`` and ``values`` (frames x channels, float64, the
    file's units and channel order, angles in degrees), as ``read_bvh`` gives it.  The values
    may be replaced or edited (any number of frames, the same channels); ``compress`` then
    codes them with the skeleton and frame time of the file they were read from."""

    def __init__(self, c_motion: "_lib.Motion", source: str):
        self._c = c_motion  # owns the skeleton's strings: freed with this object
        self.source = source
        self.skeleton = Skeleton(c_motion.skel)
        n, ch = int(c_motion.frames), int(c_motion.skel.nchannels)
        if n and ch:
            self.values = np.ctypeslib.as_array(c_motion.values, shape=(n, ch)).copy()
        else:
            self.values = np.zeros((n, ch), dtype=np.float64)

    @property
    def frames(self) -> int:
        return int(self.values.shape[0])

    @property
    def frame_time(self) -> float:
        return self.skeleton.frame_time

    def _as_c(self) -> "_lib.Motion":
        v = np.ascontiguousarray(self.values, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != self.skeleton.nchannels:
            raise SisrError(E_PARAM, f"values must be frames x {self.skeleton.nchannels}, "
                            f"not {v.shape}")
        if not np.isfinite(v).all():
            raise SisrError(-6, "values hold NaN or infinity")
        m = _lib.Motion()
        m.skel = self._c.skel  # a copy of the struct: its pointers are borrowed
        m.frames = v.shape[0]
        m.values = v.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        m._keep = v  # the array must outlive the call
        return m

    def __del__(self) -> None:
        if getattr(self, "_c", None) is not None:
            lib.sisr_motion_free(ctypes.byref(self._c))
            self._c = None

    def __repr__(self) -> str:
        return f"<sisr.Motion {self.source!r}: {self.frames} frames x {self.skeleton.nchannels}>"


def read_bvh(path: PathLike) -> Motion:
    """Read a BVH file with libsisr's parser (errors as ``file:line:col: expected ...``)."""
    m = _lib.Motion()
    err = ctypes.create_string_buffer(512)
    rc = lib.sisr_motion_read_path(os.fsencode(path), ctypes.byref(m), err, len(err))
    check(rc, os.fspath(path), err.value)
    return Motion(m, os.fspath(path))


_FK_UNITS = {"cm": 1.0, "mm": 0.1, "m": 100.0, "in": 2.54}


# compress()'s options that map one to one onto a sisr_param: (name, param, C value of it)
_PARAMS = [
    ("level", _lib.P_LEVEL, float),
    ("lossless", _lib.P_LOSSLESS, lambda v: 1.0 if v else None),
    ("max_error", _lib.P_MAX_ERROR, float),
    ("max_pos_error", _lib.P_MAX_POS_ERROR, float),
    ("units", _lib.P_UNITS, float),
    ("mean_error", _lib.P_MEAN_ERROR, float),
    ("block_frames", _lib.P_BLOCK_FRAMES, float),
    ("playback", _lib.P_PLAYBACK, lambda v: 1.0 if v else 0.0),
    ("threads", _lib.P_THREADS, float),
]
_OPTIONS = {name for name, _, _ in _PARAMS} | {"max_fk_error"}


def _fk_param(v):
    """max_fk_error as (param, value): a number of file units, or a string with a unit."""
    if not isinstance(v, str):
        return _lib.P_MAX_FK_ERROR, float(v)
    mt = re.fullmatch(r"\s*([0-9.eE+-]+)\s*(cm|mm|m|in)?\s*", v)
    if not mt:
        raise SisrError(E_PARAM, f"max_fk_error {v!r}: expected a number of file units, or one "
                        "with cm, mm, m or in")
    if mt.group(2):
        return _lib.P_MAX_FK_ERROR_CM, float(mt.group(1)) * _FK_UNITS[mt.group(2)]
    return _lib.P_MAX_FK_ERROR, float(mt.group(1))


def _cctx(options, dictionary):
    """A compression context with the options of compress() (None: the default)."""
    unknown = set(options) - _OPTIONS
    if unknown:
        raise TypeError(f"unknown options {sorted(unknown)}")
    c = lib.sisr_cctx_create()
    if not c:
        raise MemoryError("sisr_cctx_create")

    def setp(p, v, what):
        check(lib.sisr_cctx_set_param(c, p, float(v)), what, lib.sisr_cctx_message(c))

    try:
        for name, param, conv in _PARAMS:
            v = options.get(name)
            if v is not None and conv(v) is not None:
                setp(param, conv(v), name)
        if options.get("max_fk_error") is not None:
            setp(*_fk_param(options["max_fk_error"]), "max_fk_error")
        if dictionary is not None:
            img = _read_bytes(dictionary)
            check(lib.sisr_cctx_load_dictionary(c, img, len(img)), "dictionary",
                  lib.sisr_cctx_message(c))
    except BaseException:
        lib.sisr_cctx_free(c)
        raise
    return c


def _compress_to(src, fp, c) -> None:
    if isinstance(src, Motion):
        m = src._as_c()
        rc = lib.sisr_compress_motion(c, ctypes.byref(m), fp)
        check(rc, src.source, lib.sisr_cctx_message(c))
        return
    path = os.fspath(src)
    with CFile(path, "rb") as f:
        rc = lib.sisr_compress_stream(c, f.fp, os.path.basename(path).encode(), fp)
        detail = text(lib.sisr_cctx_message(c))
        # a BVH error says "name:line:col: expected ..." already
        check(rc, "" if detail.startswith(os.path.basename(path) + ":") else path, detail.encode())


def compress(src: Union[PathLike, Motion], out_path: PathLike, *,
             max_error: Optional[float] = None, max_pos_error: Optional[float] = None,
             max_fk_error: Union[None, float, str] = None, units: Optional[float] = None,
             lossless: bool = False, level: Optional[int] = None,
             mean_error: Optional[float] = None, block_frames: Optional[int] = None,
             playback: Optional[bool] = None, threads: int = 1,
             dictionary=None) -> ClipInfo:
    """Compress a BVH file (a path) or a Motion into the .sisr file out_path, as ``sisrz``
    would with the same options, and return the written clip's ClipInfo.

    max_error: rotation bound in degrees; max_pos_error: position bound in file units;
    max_fk_error: world-space bound, in file units, or a string such as "1cm" or "5mm";
    units: centimetres per file unit (default: guessed); lossless: byte-exact; level: 1..9
    preset (default 5); mean_error: mean rotation error target, degrees; block_frames: frames
    per block; playback: False for sisr 0.6's range coding; threads: blocks coded at once
    (0 = one per core; the bytes do not depend on it); dictionary: a .sisd path or bytes.
    The output appears only once it is whole."""
    c = _cctx(dict(max_error=max_error, max_pos_error=max_pos_error, max_fk_error=max_fk_error,
                   units=units, lossless=lossless, level=level, mean_error=mean_error,
                   block_frames=block_frames, playback=playback, threads=threads), dictionary)
    try:
        _write_atomically(out_path, lambda fp: _compress_to(src, fp, c) or 0, "compress",
                          lambda: b"")
    finally:
        lib.sisr_cctx_free(c)
    with open_archive(out_path, dictionary=dictionary) as a:
        return a[0].info


def decompress(path: PathLike, bvh_path: PathLike, clip: Union[int, str] = 0,
               start: int = 0, stop: Optional[int] = None, dictionary=None) -> None:
    """Write clip `clip` (index or name) of a .sisr file, or frames [start, stop) of it, as
    the BVH file bvh_path: the bytes ``unsisrz`` writes."""
    with open_archive(path, dictionary=dictionary) as a:
        try:
            c = a[clip]
        except (KeyError, IndexError):
            raise SisrError(E_PARAM, f"{os.fspath(path)}: no clip {clip!r}") from None
        c.decompress(bvh_path, start, stop)


def compress_archive(inputs: Union[Iterable[PathLike], Mapping[str, Union[PathLike, Motion]]],
                     out_path: PathLike, *, dictionary=None, **options) -> int:
    """Compress many clips into one archive.  inputs: BVH paths (each stored under its
    path as given when relative, else its file name), or a mapping from the name to store
    (a relative '/'-separated path) to a BVH path or a Motion.  options: those of compress.
    With dictionary, the .sisd image is stored in the archive.  Returns the clip count."""
    if isinstance(inputs, Mapping):
        items = list(inputs.items())
    else:
        items = []
        for p in inputs:
            p = os.fspath(p)
            items.append((p if not os.path.isabs(p) else os.path.basename(p), p))
    c = _cctx({"threads": 1, **options}, dictionary)
    try:
        with tempfile.TemporaryDirectory(prefix="sisr-") as tmp:
            one = os.path.join(tmp, "clip.sisr")

            def write(fp):
                w = lib.sisr_archive_writer_create(fp)
                if not w:
                    raise MemoryError("sisr_archive_writer_create")
                try:
                    if dictionary is not None:
                        img = _read_bytes(dictionary)
                        check(lib.sisr_archive_writer_add_dictionary(w, img, len(img)),
                              "dictionary", lib.sisr_archive_writer_message(w))
                    for name, src in items:
                        with CFile(one, "wb") as f:
                            _compress_to(src, f.fp, c)
                            if f.close() != 0:
                                raise SisrError(E_IO, f"{one}: write failed")
                        data = _read_bytes(one)
                        rc = lib.sisr_archive_writer_add(w, data, len(data), name.encode())
                        check(rc, name, lib.sisr_archive_writer_message(w))
                    rc = lib.sisr_archive_writer_finish(w)
                    check(rc, os.fspath(out_path), lib.sisr_archive_writer_message(w))
                    return 0
                finally:
                    lib.sisr_archive_writer_free(w)

            _write_atomically(out_path, write, "archive", lambda: b"")
    finally:
        lib.sisr_cctx_free(c)
    return len(items)


__all__ = ["Motion", "read_bvh", "compress", "decompress", "compress_archive"]
