"""Subcommands of the ``landvar`` CLI: each module has ``add_arguments`` and ``run``."""
