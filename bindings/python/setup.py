"""Build hook for the cffi extension poe._poe_cffi (cffi_modules cannot be
spelled in pyproject.toml) and the CPython extension poe._fastcall (one
state per call, fastcall/fastcall.c); everything else is in
pyproject.toml."""
import os
from typing import Any, List

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


class BuildExt(build_ext):
    """Object files inside the build directory. The core's sources are
    ../../libpoe/*.c, and setuptools names an object after its source's
    path under build_temp: build_temp/../../libpoe/aba.o, outside it (for
    pip's temporary build_temp, /libpoe, where every editable build on the
    machine writes and a concurrent one's objects get linked). Here each
    '..' of the path becomes a directory '_' below build_temp."""

    def build_extension(self, ext: Any) -> None:
        names = self.compiler.object_filenames

        def inside(sources: List[str], strip_dir: int = 0, output_dir: str = "") -> List[str]:
            return names([os.path.join(*("_" if p == os.pardir else p
                                         for p in os.path.normpath(s).split(os.sep)))
                          for s in sources], strip_dir, output_dir)

        self.compiler.object_filenames = inside
        try:
            super().build_extension(ext)
        finally:
            self.compiler.object_filenames = names


setup(cffi_modules=["poe_build.py:ffibuilder"], cmdclass={"build_ext": BuildExt},
      ext_modules=[Extension("poe._fastcall", sources=["fastcall/fastcall.c"],
                             extra_compile_args=["-O3"])])
