"""Build hook for the cffi extension poe._poe_cffi (cffi_modules cannot be
spelled in pyproject.toml) and the CPython extension poe._fastcall (one
state per call, fastcall/fastcall.c); everything else is in
pyproject.toml."""
from setuptools import Extension, setup

setup(cffi_modules=["poe_build.py:ffibuilder"],
      ext_modules=[Extension("poe._fastcall", sources=["fastcall/fastcall.c"],
                             extra_compile_args=["-O3"])])
