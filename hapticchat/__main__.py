"""`python -m hapticchat` runs the command line."""

from hapticchat.cli import main

raise SystemExit(main())
