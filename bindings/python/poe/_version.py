"""The package's version (one place: __init__ and the sweep's workers read it)."""
__version__ = "0.1.0"
