"""``python -m landvar`` is the same as the ``landvar`` console script."""

from landvar.cli import main

raise SystemExit(main())
