"""`python -m firmware_protocol.vectors`: regenerate the committed vector files."""

from __future__ import annotations

import sys

from . import write_all

for path in write_all():
    print(f"wrote {path}", file=sys.stderr)
