# Type stub of the cffi extension built by poe_build.py (API mode): the FFI
# object and the compiled library (its functions are declared in poe_build.CDEF).
from typing import Any

ffi: Any
lib: Any
