"""One module per ``miracle`` subcommand, each with ``register(subparsers)``."""
