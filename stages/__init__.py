"""Pipeline stages, one package each; ``stages.common`` is the shared I/O layer they may all use.

A stage is a function ``run(config) -> result``: a frozen, typed config in, artifacts written, a typed
result out. Stages import ``schemas`` and ``stages.common`` but never each other or ``pipeline``.
"""
