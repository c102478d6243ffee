"""``python -m shearzone`` is the ``shearzone`` command."""

from shearzone.cli import main

raise SystemExit(main())
