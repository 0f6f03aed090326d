"""Build hook for the cffi extension poe._poe_cffi (cffi_modules cannot be
spelled in pyproject.toml); everything else is in pyproject.toml."""
from setuptools import setup

setup(cffi_modules=["poe_build.py:ffibuilder"])
