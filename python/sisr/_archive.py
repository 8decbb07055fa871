"""Reading .sisr files: an archive of clips (a one-clip file is an archive of one)."""

from __future__ import annotations

import builtins
import ctypes
import os
import tempfile
import threading
from dataclasses import dataclass
from typing import Iterator, List, Optional, Union

import numpy as np

from . import _lib
from ._errors import E_PARAM, CFile, SisrError, check, text
from ._lib import lib
from ._skeleton import Skeleton

PathLike = Union[str, os.PathLike]


@dataclass(frozen=True)
class ClipInfo:
    """What ``unsisrz -lv`` shows of a clip: its size, rate, hierarchy and bounds."""

    name: str
    frames: int
    frame_time: float          #: seconds
    frame_time_text: str       #: as written in the BVH file
    joints: int                #: ROOT and JOINT nodes
    end_sites: int
    channels: int              #: values per frame
    lossless: bool
    max_error: float           #: rotation bound, degrees (0 when lossless)
    max_pos_error: float       #: position bound, file units (0 when lossless)
    max_fk_error: float        #: world-space bound, file units (0: none)
    cm_per_unit: float         #: with a world-space bound: centimetres per file unit
    mean_error: float          #: mean-error target, degrees (0: none)
    original_size: int         #: bytes of the BVH file compressed
    compressed_size: int       #: bytes of the clip in the .sisr file
    output_size: int           #: bytes of the BVH file the decoder writes
    blocks: int
    playback: bool             #: blocks in the playback coding (SPEC.md 6.12)
    format_version: int

    @property
    def fps(self) -> float:
        """Frames per second (0 for a frame time of 0)."""
        return 1.0 / self.frame_time if self.frame_time > 0 else 0.0

    @property
    def duration(self) -> float:
        """Seconds of motion."""
        return self.frames * self.frame_time

    @property
    def ratio(self) -> float:
        """original_size / compressed_size."""
        return self.original_size / self.compressed_size if self.compressed_size else 0.0


_LAYOUTS = {"channels": _lib.LAYOUT_CHANNELS, "local_qt": _lib.LAYOUT_LOCAL_QT,
            "world": _lib.LAYOUT_WORLD}


class Clip:
    """One clip of an archive.  Arrays are float32, frame-major; frame ranges are
    ``[start, stop)`` with ``0 <= start <= stop <= frames`` (stop None: to the end), and only
    the blocks holding them are decoded."""

    def __init__(self, archive: "Archive", index: int, name: str):
        self._archive = archive
        self.index = index
        self.name = name
        self._info: Optional[ClipInfo] = None
        self._player = ctypes.c_void_p()
        self._skeleton: Optional[Skeleton] = None
        self._lock = threading.Lock()  # a player is one thread's at a time

    def __repr__(self) -> str:
        return f"<sisr.Clip {self.name!r} of {self._archive.path!r}>"

    @property
    def info(self) -> ClipInfo:
        """The clip's header: frames, rate, hierarchy size, bounds, sizes."""
        if self._info is None:
            self._info = self._archive._clip_info(self.index, self.name)
        return self._info

    @property
    def frames(self) -> int:
        return self.info.frames

    @property
    def frame_time(self) -> float:
        return self.info.frame_time

    @property
    def fps(self) -> float:
        return self.info.fps

    def _open_player(self):
        """The clip's player (opened on first use); the caller holds self._lock."""
        if not self._player:
            with self._archive._lock:
                a = self._archive._handle()
                rc = lib.sisr_player_open(ctypes.byref(self._player), a, self.index)
                check(rc, f"{self._archive.path}: {self.name}",
                      lib.sisr_dctx_message(self._archive._dctx))
        return self._player

    @property
    def skeleton(self) -> Skeleton:
        """Joint names, parents, offsets, channels and End Sites."""
        if self._skeleton is None:
            with self._lock:
                p = self._open_player()
                self._skeleton = Skeleton(lib.sisr_player_skeleton(p).contents)
        return self._skeleton

    def _range(self, start: int, stop: Optional[int]) -> tuple:
        n = self.frames
        stop = n if stop is None else int(stop)
        start = int(start)
        if not 0 <= start <= stop <= n:
            raise SisrError(E_PARAM, f"{self.name}: frames [{start}, {stop}) are not within "
                            f"the clip's {n}")
        return start, stop - start

    def channels(self, start: int = 0, stop: Optional[int] = None) -> np.ndarray:
        """Frames [start, stop) as an array (frames x channels), the file's channels in its
        order: the numbers ``unsisrz`` writes, each rounded to float32 (angles in degrees)."""
        first, count = self._range(start, stop)
        out = np.empty((count, self.info.channels), dtype=np.float32)
        if count:
            with self._archive._lock:
                a = self._archive._handle()
                rc = lib.sisr_archive_decode_frames(a, self.index, first, count,
                                                    out.ctypes.data_as(ctypes.c_void_p))
                check(rc, f"{self._archive.path}: {self.name}",
                      lib.sisr_dctx_message(self._archive._dctx))
        return out

    def _layout(self, layout: int, start: int, stop: Optional[int], width: int) -> np.ndarray:
        """Frames [start, stop) of a player layout, shaped frames x items x width."""
        first, count = self._range(start, stop)
        with self._lock:
            p = self._open_player()
            n = lib.sisr_player_layout_size(p, layout)
            out = np.empty((count, n), dtype=np.float32)
            if count:
                rc = lib.sisr_player_frames_into(p, first, count, layout,
                                                 out.ctypes.data_as(ctypes.c_void_p))
                check(rc, f"{self._archive.path}: {self.name}", lib.sisr_player_message(p))
        return out.reshape(count, n // width, width)

    def local_transforms(self, start: int = 0, stop: Optional[int] = None) -> np.ndarray:
        """Frames x joints x 7: each joint's local rotation as a unit quaternion (x, y, z, w,
        w >= 0) and its translation from the parent (the OFFSET, with the position channels
        in place of its components)."""
        return self._layout(_lib.LAYOUT_LOCAL_QT, start, stop, 7)

    def local_quaternions(self, start: int = 0, stop: Optional[int] = None) -> np.ndarray:
        """Frames x joints x 4: each joint's local rotation (x, y, z, w), w >= 0."""
        return np.ascontiguousarray(self.local_transforms(start, stop)[:, :, :4])

    def local_translations(self, start: int = 0, stop: Optional[int] = None) -> np.ndarray:
        """Frames x joints x 3: each joint's translation from its parent."""
        return np.ascontiguousarray(self.local_transforms(start, stop)[:, :, 4:])

    def world_positions(self, start: int = 0, stop: Optional[int] = None) -> np.ndarray:
        """Frames x nodes x 3: the world position of every joint and End Site (forward
        kinematics of the file's hierarchy, SPEC.md 10.1; what max_fk_error bounds)."""
        return self._layout(_lib.LAYOUT_WORLD, start, stop, 3)

    def sample(self, t: float, layout: str = "channels") -> np.ndarray:
        """The pose at t seconds, interpolated between the two nearest frames (positions
        linearly, rotations by quaternion slerp).  layout: "channels", "local_qt" (joints x
        7) or "world" (nodes x 3)."""
        if layout not in _LAYOUTS:
            raise SisrError(E_PARAM, f"unknown layout {layout!r} (channels, local_qt, world)")
        code = _LAYOUTS[layout]
        with self._lock:
            p = self._open_player()
            n = lib.sisr_player_layout_size(p, code)
            out = np.empty(n, dtype=np.float32)
            rc = lib.sisr_player_sample(p, float(t), code, out.ctypes.data_as(ctypes.c_void_p))
            check(rc, f"{self._archive.path}: {self.name}", lib.sisr_player_message(p))
        return out if code == _lib.LAYOUT_CHANNELS else out.reshape(-1, 7 if code == 1 else 3)

    def decompress(self, bvh_path: PathLike, start: int = 0, stop: Optional[int] = None) -> None:
        """Write the clip (or frames [start, stop) of it, as a complete BVH file) to bvh_path:
        the bytes ``unsisrz`` writes.  The file appears only once it is whole."""
        first, count = self._range(start, stop)
        whole = first == 0 and count == self.frames
        if count == 0:
            raise SisrError(E_PARAM, f"{self.name}: an empty frame range")

        def write(fp):
            a = self._archive._handle()
            if whole:
                return lib.sisr_archive_decode(a, self.index, fp)
            return lib.sisr_archive_decode_range(a, self.index, first, count, fp)

        with self._archive._lock:
            _write_atomically(bvh_path, write, f"{self._archive.path}: {self.name}",
                              lambda: lib.sisr_dctx_message(self._archive._dctx))

    def _close(self) -> None:
        if self._player:
            lib.sisr_player_free(self._player)
            self._player = ctypes.c_void_p()


def _read_umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


_UMASK = _read_umask()  # read once, at import: os.umask can only be read by setting it


def _write_atomically(path: PathLike, write, what: str, message) -> None:
    """Run write(FILE*) into a temporary file beside `path`, then rename it to `path`; on
    any error the temporary file is removed and `path` is left as it was."""
    path = os.fspath(path)
    fd, tmp = tempfile.mkstemp(prefix=".sisr-", dir=os.path.dirname(os.path.abspath(path)))
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's 0600 would outlive the rename; sisrz's mode
    try:
        with CFile(tmp, "wb") as f:
            rc = write(f.fp)
            check(rc, what, message())
            if f.close() != 0:
                raise SisrError(-2, f"{path}: {os.strerror(ctypes.get_errno())}")
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _read_bytes(data: Union[bytes, PathLike]) -> bytes:
    if isinstance(data, (bytes, bytearray, memoryview)):
        return bytes(data)
    with builtins.open(data, "rb") as f:
        return f.read()


class Archive:
    """An open .sisr file: ``len(a)``, ``a[i]``, ``a["walk/01.bvh"]``, ``for clip in a``.

    Use it as a context manager, or call close(); the clips' arrays stay valid after."""

    def __init__(self, path: PathLike, dictionary=None, threads: int = 1,
                 memlimit: Optional[int] = None):
        self.path = os.fspath(path)
        # held around every call on the C archive and its dctx (whose message an error
        # reads), and by close(): a clip's call never meets a closed archive
        self._lock = threading.RLock()
        self._a = ctypes.c_void_p()
        self._dctx = lib.sisr_dctx_create()
        if not self._dctx:
            raise MemoryError("sisr_dctx_create")
        self._file: Optional[CFile] = None
        self._clips: List[Clip] = []
        try:
            check(lib.sisr_dctx_set_threads(self._dctx, int(threads)), "threads")
            if memlimit is not None:
                check(lib.sisr_dctx_set_memlimit(self._dctx, int(memlimit)), "memlimit")
            if dictionary is not None:
                img = _read_bytes(dictionary)
                check(lib.sisr_dctx_load_dictionary(self._dctx, img, len(img)), "dictionary",
                      lib.sisr_dctx_message(self._dctx))
            self._file = CFile(self.path, "rb")
            rc = lib.sisr_archive_open(self._dctx, self._file.fp, ctypes.byref(self._a))
            check(rc, self.path, lib.sisr_dctx_message(self._dctx))
            e = _lib.ClipEntry()
            for i in range(lib.sisr_archive_clips(self._a)):
                lib.sisr_archive_entry(self._a, i, ctypes.byref(e))
                self._clips.append(Clip(self, i, text(e.name)))
        except BaseException:
            self.close()
            raise

    def _handle(self):
        if not self._a:
            raise SisrError(E_PARAM, f"{self.path}: the archive is closed")
        return self._a

    def _clip_info(self, i: int, name: str) -> ClipInfo:
        info = _lib.Info()
        with self._lock:
            rc = lib.sisr_archive_info(self._handle(), i, ctypes.byref(info))
            check(rc, f"{self.path}: {name}", lib.sisr_dctx_message(self._dctx))
        return ClipInfo(
            name=name, frames=int(info.frames), frame_time=float(info.frame_time),
            frame_time_text=text(info.frame_time_text), joints=int(info.joints),
            end_sites=int(info.end_sites), channels=int(info.channels),
            lossless=bool(info.lossless), max_error=float(info.max_error),
            max_pos_error=float(info.max_pos_error), max_fk_error=float(info.max_fk_error),
            cm_per_unit=float(info.cm_per_unit), mean_error=float(info.mean_error),
            original_size=int(info.original_size), compressed_size=int(info.compressed_size),
            output_size=int(info.output_size), blocks=int(info.blocks),
            playback=bool(info.playback), format_version=int(info.format_version))

    @property
    def clips(self) -> List[Clip]:
        """The clips, in the archive's order."""
        return list(self._clips)

    @property
    def indexed(self) -> bool:
        """True for an archive, False for a plain one-clip file."""
        with self._lock:
            return bool(lib.sisr_archive_indexed(self._handle()))

    def __len__(self) -> int:
        return len(self._clips)

    def __iter__(self) -> Iterator[Clip]:
        return iter(list(self._clips))

    def __getitem__(self, key: Union[int, str]) -> Clip:
        if isinstance(key, str):
            with self._lock:
                i = lib.sisr_archive_find(self._handle(), key.encode())
            if i < 0:
                raise KeyError(key)
            return self._clips[i]
        return self._clips[key]

    def __contains__(self, name: str) -> bool:
        if not isinstance(name, str):
            return False
        with self._lock:
            return lib.sisr_archive_find(self._handle(), name.encode()) >= 0

    def close(self) -> None:
        """Release the file and the decoders (also done when the object is collected).  Calls
        still running in other threads finish first; later ones raise SisrError."""
        with self._lock:  # no archive call is running, and none starts: _handle() refuses
            a, self._a = self._a, ctypes.c_void_p()
        for c in self._clips:  # a clip's player call runs under its lock
            with c._lock:
                c._close()
        with self._lock:
            if a:
                lib.sisr_archive_close(a)
            if self._file is not None:
                self._file.close()
                self._file = None
            if self._dctx:
                lib.sisr_dctx_free(self._dctx)
                self._dctx = None

    def __enter__(self) -> "Archive":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self) -> str:
        return f"<sisr.Archive {self.path!r}, {len(self._clips)} clip(s)>"


def open(path: PathLike, dictionary=None, threads: int = 1,
         memlimit: Optional[int] = None) -> Archive:  # noqa: A001 (the module's verb)
    """Open a .sisr file (an archive, or a one-clip file as an archive of one clip).

    dictionary: a .sisd file's path or bytes, for files made with ``sisrz -D``; threads:
    blocks decoded at once (0 = one per core); memlimit: bytes the decoder may allocate."""
    return Archive(path, dictionary=dictionary, threads=threads, memlimit=memlimit)
