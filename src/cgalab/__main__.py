"""``python -m cgalab`` is the ``cgalab`` command."""

from cgalab.cli import main

raise SystemExit(main())
