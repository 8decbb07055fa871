"""Fixtures of the Python package's tests: the programs under test, the clips, a work dir.

Run by tests/cli/test_python.sh (make test) with SISRZ, SISR_TOP, SISR_LIBRARY and, when
../shared/corpus is there, SISR_CORPUS_DIR (its clips unpacked); standalone:
    SISR_LIBRARY=$PWD/libsisr.so PYTHONPATH=python python3 -m pytest python/tests
"""

import os
import subprocess

import pytest

TOP = os.environ.get("SISR_TOP") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SISRZ = os.environ.get("SISRZ") or os.path.join(TOP, "sisrz")
SAMPLES = sorted(os.path.join(TOP, "corpus", "bvh", f) for f in os.listdir(os.path.join(TOP, "corpus", "bvh"))
                 if f.endswith(".bvh"))
# one clip of each dataset of ../shared/corpus (MANIFEST.tsv names them)
CORPUS_PICKS = ["cmu_daz/02_04.bvh", "cmu_mb/01_01.bvh", "cmu_mb_crlf/05_06.bvh",
                "cmu_iclone/007_01.bvh", "bandai1/dataset-1_dash_normal_001.bvh"]


def corpus_clips():
    d = os.environ.get("SISR_CORPUS_DIR")
    if not d:
        return []
    return [os.path.join(d, p) for p in CORPUS_PICKS if os.path.exists(os.path.join(d, p))]


def sisrz(*args, cwd=None):
    """Run sisrz; returns its stdout bytes (raises on a nonzero exit)."""
    r = subprocess.run([SISRZ, "-q", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       cwd=cwd)
    if r.returncode != 0:
        raise AssertionError(f"sisrz {' '.join(args)}: exit {r.returncode}: {r.stderr.decode()}")
    return r.stdout


@pytest.fixture
def work(tmp_path):
    return tmp_path
