# Type stub of the cffi extension built by poe_build.py (API mode): the FFI
# object and the compiled library, whose declarations are the preprocessed
# public headers (include/poe/*.h) and the glue's (bindings/python/glue/poepy.h).
from typing import Any

ffi: Any
lib: Any
