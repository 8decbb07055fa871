"""ctypes declarations of libsisr's C API (include/sisr.h) and the loading of libsisr.so.

Only this module knows the C side: the rest of the package calls ``lib`` (the library with
argument and result types set) and ``libc`` (fopen/fclose: the C API reads and writes stdio
streams).  The struct mirrors below follow include/sisr.h field by field; the library's
version is checked at load, and the soname carries the ABI (a new minor version of sisr 0.x
is a new soname), so a mirror never meets a struct of another layout.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os

# The library version these declarations are written against: major * 100 + minor of
# SISR_VERSION_NUMBER (the soname is libsisr.so.0.MINOR while the major version is 0).
ABI_VERSION = 7
SONAME = "libsisr.so.0.7"

c_char_p = ctypes.c_char_p
c_int = ctypes.c_int
c_uint = ctypes.c_uint
c_size_t = ctypes.c_size_t
c_u64 = ctypes.c_uint64
c_u32 = ctypes.c_uint32
c_double = ctypes.c_double
c_void_p = ctypes.c_void_p
FILE_p = ctypes.c_void_p


class Joint(ctypes.Structure):
    _fields_ = [
        ("name", c_char_p),
        ("parent", c_int),
        ("depth", c_int),
        ("is_end_site", c_int),
        ("offset", c_double * 3),
        ("nch", c_int),
        ("ch", ctypes.c_ubyte * 6),
        ("first_channel", c_int),
    ]


class Skeleton(ctypes.Structure):
    _fields_ = [
        ("nodes", ctypes.POINTER(Joint)),
        ("nnodes", c_int),
        ("njoints", c_int),
        ("nroots", c_int),
        ("nchannels", c_int),
        ("prefix", ctypes.POINTER(ctypes.c_char)),
        ("prefix_len", c_size_t),
        ("skeleton_off", c_size_t),
        ("skeleton_len", c_size_t),
        ("frame_time_text", c_char_p),
        ("frame_time", c_double),
        ("frames_declared", ctypes.c_longlong),
        ("frames_text", ctypes.c_char * 40),
        ("has_bom", c_int),
        ("eol_crlf", c_int),
        ("eol", c_int),
    ]


class Motion(ctypes.Structure):
    _fields_ = [
        ("skel", Skeleton),
        ("frames", c_u64),
        ("values", ctypes.POINTER(c_double)),
    ]


class Info(ctypes.Structure):
    _fields_ = [
        ("format_version", c_uint),
        ("original_name", c_char_p),
        ("frames", c_u64),
        ("joints", c_uint),
        ("end_sites", c_uint),
        ("channels", c_uint),
        ("frame_time_text", c_char_p),
        ("frame_time", c_double),
        ("original_size", c_u64),
        ("compressed_size", c_u64),
        ("lossless", c_int),
        ("max_error", c_double),
        ("max_pos_error", c_double),
        ("blocks", c_uint),
        ("checksum", c_u32),
        ("output_size", c_u64),
        ("dict_id", c_u32),
        ("method", c_uint),
        ("model_blocks", c_uint),
        ("max_fk_error", c_double),
        ("cm_per_unit", c_double),
        ("units_guessed", c_int),
        ("mean_error", c_double),
        ("lossless_zeros", c_int),
        ("playback", c_int),
    ]


class ClipEntry(ctypes.Structure):
    _fields_ = [
        ("name", c_char_p),
        ("frames", c_u64),
        ("channels", c_uint),
        ("frame_time_text", c_char_p),
        ("frame_time", c_double),
        ("original_size", c_u64),
        ("compressed_size", c_u64),
        ("output_size", c_u64),
    ]


# sisr_param values (include/sisr.h)
P_LEVEL = 1
P_MAX_ERROR = 2
P_MAX_POS_ERROR = 3
P_LOSSLESS = 4
P_BLOCK_FRAMES = 5
P_METHOD = 6
P_INPUT_SIZE = 7
P_THREADS = 18
P_MAX_FK_ERROR = 19
P_MAX_FK_ERROR_CM = 20
P_UNITS = 21
P_MEAN_ERROR = 22
P_PLAYBACK = 23

LAYOUT_CHANNELS = 0
LAYOUT_LOCAL_QT = 1
LAYOUT_WORLD = 2

# (name, result type, argument types)
_PROTOTYPES = [
    ("sisr_version_number", c_uint, []),
    ("sisr_version_string", c_char_p, []),
    ("sisr_error_name", c_char_p, [c_int]),
    ("sisr_motion_read_path", c_int, [c_char_p, ctypes.POINTER(Motion), c_char_p, c_size_t]),
    ("sisr_motion_free", None, [ctypes.POINTER(Motion)]),
    ("sisr_cctx_create", c_void_p, []),
    ("sisr_cctx_free", None, [c_void_p]),
    ("sisr_cctx_set_param", c_int, [c_void_p, c_int, c_double]),
    ("sisr_cctx_message", c_char_p, [c_void_p]),
    ("sisr_cctx_load_dictionary", c_int, [c_void_p, c_char_p, c_size_t]),
    ("sisr_compress_stream", c_int, [c_void_p, FILE_p, c_char_p, FILE_p]),
    ("sisr_compress_motion", c_int, [c_void_p, ctypes.POINTER(Motion), FILE_p]),
    ("sisr_dctx_create", c_void_p, []),
    ("sisr_dctx_free", None, [c_void_p]),
    ("sisr_dctx_set_threads", c_int, [c_void_p, c_int]),
    ("sisr_dctx_set_memlimit", c_int, [c_void_p, c_u64]),
    ("sisr_dctx_message", c_char_p, [c_void_p]),
    ("sisr_dctx_load_dictionary", c_int, [c_void_p, c_char_p, c_size_t]),
    ("sisr_archive_open", c_int, [c_void_p, FILE_p, ctypes.POINTER(c_void_p)]),
    ("sisr_archive_close", None, [c_void_p]),
    ("sisr_archive_clips", c_size_t, [c_void_p]),
    ("sisr_archive_indexed", c_int, [c_void_p]),
    ("sisr_archive_entry", None, [c_void_p, c_size_t, ctypes.POINTER(ClipEntry)]),
    ("sisr_archive_info", c_int, [c_void_p, c_size_t, ctypes.POINTER(Info)]),
    ("sisr_archive_find", ctypes.c_long, [c_void_p, c_char_p]),
    ("sisr_archive_decode", c_int, [c_void_p, c_size_t, FILE_p]),
    ("sisr_archive_decode_range", c_int, [c_void_p, c_size_t, c_u64, c_u64, FILE_p]),
    ("sisr_archive_decode_frames", c_int, [c_void_p, c_size_t, c_u64, c_u64, c_void_p]),
    ("sisr_player_open", c_int, [ctypes.POINTER(c_void_p), c_void_p, c_size_t]),
    ("sisr_player_free", None, [c_void_p]),
    ("sisr_player_frames", c_u64, [c_void_p]),
    ("sisr_player_skeleton", ctypes.POINTER(Skeleton), [c_void_p]),
    ("sisr_player_layout_size", c_size_t, [c_void_p, c_int]),
    ("sisr_player_sample", c_int, [c_void_p, c_double, c_int, c_void_p]),
    ("sisr_player_frames_into", c_int, [c_void_p, c_u64, c_u64, c_int, c_void_p]),
    ("sisr_player_message", c_char_p, [c_void_p]),
    ("sisr_archive_writer_create", c_void_p, [FILE_p]),
    ("sisr_archive_writer_free", None, [c_void_p]),
    ("sisr_archive_writer_message", c_char_p, [c_void_p]),
    ("sisr_archive_writer_add_dictionary", c_int, [c_void_p, c_char_p, c_size_t]),
    ("sisr_archive_writer_add", c_int, [c_void_p, c_char_p, c_size_t, c_char_p]),
    ("sisr_archive_writer_finish", c_int, [c_void_p]),
]


def _candidates():
    """Where libsisr.so is looked for, first found first."""
    env = os.environ.get("SISR_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    # the copy `pip install ./python` or the Blender add-on's zip puts beside the package
    yield from sorted(glob.glob(os.path.join(here, "libsisr.so.*")), reverse=True)
    # an installed library (make install): by its soname, through the dynamic loader
    yield SONAME
    found = ctypes.util.find_library("sisr")
    if found:
        yield found


def _load():
    errors = []
    for path in _candidates():
        try:
            lib = ctypes.CDLL(path)
        except OSError as e:
            errors.append(f"{path}: {e}")
            continue
        for name, res, args in _PROTOTYPES:
            try:
                fn = getattr(lib, name)
            except AttributeError:
                errors.append(f"{path}: has no {name} (an older libsisr)")
                break
            fn.restype = res
            fn.argtypes = args
        else:
            v = lib.sisr_version_number()
            if v // 100 != ABI_VERSION:
                errors.append(f"{path}: libsisr {lib.sisr_version_string().decode()} is not "
                              f"0.{ABI_VERSION}.x, the version this package is for")
                continue
            return lib
    raise ImportError("sisr: cannot load libsisr (build it with `make`, install it with "
                      "`make install`, or set SISR_LIBRARY to its path): " + "; ".join(errors))


lib = _load()

libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
libc.fopen.restype = FILE_p
libc.fopen.argtypes = [c_char_p, c_char_p]
libc.fclose.restype = c_int
libc.fclose.argtypes = [FILE_p]
libc.fflush.restype = c_int
libc.fflush.argtypes = [FILE_p]
