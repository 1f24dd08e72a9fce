"""The package's one-line error, light to import: a command checks its inputs and output
place with it before its heavy imports (and before it starts the worker pool)."""


class ConfigError(Exception):
    """An invalid config; the message is one line: ``<file>: <key.path>: <problem>``."""
