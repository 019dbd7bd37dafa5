"""``python -m cgalab`` is the ``cgalab`` command."""

from cgalab.cli import main

if __name__ == "__main__":  # (importing the module, as the reference site's autodoc does, runs nothing)
    raise SystemExit(main())
