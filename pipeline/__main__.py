"""``python -m pipeline`` is the ``miracle`` CLI."""

from pipeline.cli import main

raise SystemExit(main())
