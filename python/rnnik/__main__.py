"""``python -m rnnik``: see ``rnnik.cli``."""

from rnnik.cli import main

raise SystemExit(main())
