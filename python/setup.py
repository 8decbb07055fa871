"""Installs the sisr package: `pip install ./python` (after `make`, which builds libsisr.so).

No compiler is needed: the package is pure Python over libsisr.so (ctypes).  The library
built beside this folder (../libsisr.so.VERSION) is copied into the package, so the installed
package works without `make install`; without it, the package loads the installed
libsisr.so.0.MINOR (or $SISR_LIBRARY).  There is deliberately no pyproject.toml: pip then
builds with the setuptools already installed (python3-setuptools), which works offline.
"""

import glob
import os
import shutil

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))


def version():
    with open(os.path.join(HERE, "..", "include", "sisr.h")) as f:
        for line in f:
            if line.startswith("#define SISR_VERSION_STRING"):
                return line.split('"')[1]
    raise RuntimeError("no SISR_VERSION_STRING in include/sisr.h")


class BuildWithLibrary(build_py):
    """build_py that also puts the built libsisr.so.VERSION into the package."""

    def run(self):
        super().run()
        libs = sorted(glob.glob(os.path.join(HERE, "..", f"libsisr.so.{version()}")))
        if not libs:
            print("setup.py: ../libsisr.so.%s not found (run make first): the package will "
                  "load the installed libsisr" % version())
        for lib in libs:
            dest = os.path.join(self.build_lib, "sisr", os.path.basename(lib))
            shutil.copyfile(lib, dest)
            os.chmod(dest, 0o755)


setup(
    name="sisr",
    version=version(),
    description="Read and write .sisr motion-capture files (compressed BVH) with numpy",
    long_description=open(os.path.join(HERE, "README.md")).read(),
    long_description_content_type="text/markdown",
    packages=["sisr"],
    package_data={"sisr": ["py.typed"]},
    python_requires=">=3.8",
    install_requires=["numpy"],
    cmdclass={"build_py": BuildWithLibrary},
    zip_safe=False,
)
