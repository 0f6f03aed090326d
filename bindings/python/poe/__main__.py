"""python -m poe: the `poe` command line (see poe.cli)."""
from .cli import main

raise SystemExit(main())
