"""Composition: each module here wires the parts together for one CLI command."""
