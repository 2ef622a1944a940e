"""``python -m halfcar_isd``: the command-line interface (see :mod:`halfcar_isd.cli`)."""

from .cli import main

raise SystemExit(main())
