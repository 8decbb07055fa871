"""sisr: read and write .sisr motion-capture files (BVH compressed by sisrz) from Python.

A thin layer over libsisr (ctypes over libsisr.so: no compiler needed to install it, and one
package for every CPython 3 of the machine and Blender's), with arrays as numpy:

    import sisr
    with sisr.open("walk.sisr") as a:
        clip = a.clips[0]
        print(clip.info.frames, clip.fps, clip.skeleton.names[:3])
        angles = clip.channels(0, 100)          # float32, frames x channels
        pos = clip.world_positions()            # float32, frames x nodes x 3
    sisr.compress("walk.bvh", "walk.sisr", max_fk_error="1cm")

Every error raises SisrError (``code``: the sisr_error value, ``message``: the detail).
"""

from ._archive import Archive, Clip, ClipInfo, open
from ._compress import Motion, compress, compress_archive, decompress, read_bvh
from ._errors import (E_BVH_SYNTAX, E_BVH_VALUE, E_CORRUPT, E_DICTIONARY, E_FORMAT,
                      E_GENERIC, E_INTERRUPTED, E_IO, E_LIMIT, E_MEMLIMIT, E_NOMEM,
                      E_PARAM, E_TRUNCATED, E_UNSUPPORTED, SisrError)
from ._lib import lib as _clib
from ._skeleton import Joint, Skeleton

__version__ = _clib.sisr_version_string().decode()
library_version = __version__

__all__ = [
    "open", "Archive", "Clip", "ClipInfo", "Skeleton", "Joint", "Motion", "read_bvh",
    "compress", "decompress", "compress_archive", "SisrError",
    "E_GENERIC", "E_IO", "E_NOMEM", "E_PARAM", "E_BVH_SYNTAX", "E_BVH_VALUE", "E_FORMAT",
    "E_UNSUPPORTED", "E_CORRUPT", "E_TRUNCATED", "E_MEMLIMIT", "E_LIMIT", "E_INTERRUPTED",
    "E_DICTIONARY",
]
