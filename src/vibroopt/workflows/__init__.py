"""Workflows: a config in, a run folder out (the CLI's commands call these).

Each module is one workflow and imports the layers it needs (``config``, ``results``,
``plots``) inside its functions; importing this package imports nothing.
"""
