"""The package's one exception type, and the checks that raise it."""

from __future__ import annotations

import ctypes
import os

from ._lib import lib, libc

# sisr_error codes (include/sisr.h); their values never change meaning
E_GENERIC = -1
E_IO = -2
E_NOMEM = -3
E_PARAM = -4
E_BVH_SYNTAX = -5
E_BVH_VALUE = -6
E_FORMAT = -7
E_UNSUPPORTED = -8
E_CORRUPT = -9
E_TRUNCATED = -10
E_MEMLIMIT = -11
E_LIMIT = -12
E_INTERRUPTED = -13
E_DICTIONARY = -14


class SisrError(Exception):
    """An error of libsisr, or of the package's own checks.

    ``code`` is the sisr_error value (a negative int, e.g. ``sisr.E_CORRUPT``), ``name``
    its short name ("corrupt", "truncated", ...), ``message`` the detail
    ("clip.bvh:12:5: expected OFFSET", "walk.sisr: block 3: checksum mismatch").
    """

    def __init__(self, code: int, message: str):
        self.code = int(code)
        self.name = lib.sisr_error_name(self.code).decode()
        self.message = message or self.name
        super().__init__(self.message)

    def __repr__(self) -> str:
        return f"SisrError({self.name}, {self.message!r})"


def text(p) -> str:
    """A C string (bytes or None) as text."""
    return p.decode("utf-8", "replace") if p else ""


def check(rc: int, what: str, detail: bytes | None = None) -> None:
    """Raise SisrError for a failed call (rc < 0), with `what` and the library's detail."""
    if rc < 0:
        d = text(detail) or text(lib.sisr_error_name(rc))
        raise SisrError(rc, f"{what}: {d}" if what else d)


class CFile:
    """A stdio FILE* for the C API, closed on leaving the `with` block."""

    def __init__(self, path: str | os.PathLike, mode: str):
        self.path = os.fspath(path)
        self.fp = libc.fopen(os.fsencode(self.path), mode.encode())
        if not self.fp:
            err = ctypes.get_errno()
            raise SisrError(E_IO, f"{self.path}: {os.strerror(err)}")

    def close(self) -> int:
        rc = 0
        if self.fp:
            rc = libc.fclose(self.fp)
            self.fp = None
        return rc

    def __enter__(self) -> "CFile":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        self.close()
