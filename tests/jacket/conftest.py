"""Jacket test targets: the same driver suite runs on each.

A test taking `jacket_target` runs once per target: the emulator in process and on a pty by
default, or only the port given with `pytest --jacket-port URL` (a real board, or the firmware
under simavr). A target is a context manager in `jacket_targets.TARGETS` that yields a
`JacketTarget`; to add one (e.g. "simavr": build the firmware, start the simavr harness, yield
its pty path), add a factory there and its name to `DEFAULT_TARGETS`. `emulator` is None on
targets whose motors can only be seen through STATUS; `unplug`/`replug` are None where the
cable cannot be pulled.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from jacket_targets import DEFAULT_TARGETS, TARGETS, JacketTarget


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "jacket_target" in metafunc.fixturenames:
        if metafunc.config.getoption("--jacket-port"):
            params = [pytest.param("port", marks=pytest.mark.hardware)]
        else:
            params = [pytest.param(name) for name in DEFAULT_TARGETS]
        metafunc.parametrize("jacket_target", params, indirect=True)


@pytest.fixture
def jacket_target(request: pytest.FixtureRequest) -> Iterator[JacketTarget]:
    with TARGETS[request.param](request.config) as target:
        yield target
