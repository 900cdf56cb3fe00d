"""The command line: parse arguments, load the configuration, call one function in `apps/`.

No logic lives here. Every error a user can cause reaches `main` as a `HapticChatError` and is
printed as one line on stderr with the error's exit code (2 for configuration errors);
`--verbose` adds the traceback and debug logging.
"""

from __future__ import annotations

import argparse
import logging
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from hapticchat import __version__
from hapticchat.config import load_config
from hapticchat.errors import HapticChatError
from hapticchat.settings import Config

__all__ = ["build_parser", "main"]

Handler = Callable[[argparse.Namespace, Config], int]
Subparsers = Any  # argparse's _SubParsersAction is private


def _common() -> argparse.ArgumentParser:
    # SUPPRESS lets the options appear before or after the command without one hiding the other.
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--config", type=Path, default=argparse.SUPPRESS, metavar="FILE",
        help="settings file overriding configs/default.yaml key by key",
    )
    common.add_argument(
        "-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
        help="debug logging and full tracebacks",
    )
    return common


_COMMON = _common()


def _command(subparsers: Subparsers, name: str, help_text: str) -> argparse.ArgumentParser:
    parser: argparse.ArgumentParser = subparsers.add_parser(
        name, help=help_text, description=help_text, parents=[_COMMON]
    )
    return parser


def _group(subparsers: Subparsers, name: str, help_text: str) -> Subparsers:
    parser = _command(subparsers, name, help_text)
    group = parser.add_subparsers(dest=f"{name}_command", metavar="COMMAND", required=True)
    return group


# --- config ------------------------------------------------------------------------------------


def _add_config(subparsers: Subparsers) -> None:
    group = _group(subparsers, "config", "show or check the configuration")
    show = _command(group, "show", "print the merged configuration as YAML")
    show.set_defaults(run=_run_config_show)
    check = _command(group, "check", "validate a settings file (default: the effective one)")
    check.add_argument("file", nargs="?", type=Path, help="YAML file to check")
    check.set_defaults(run=_run_config_check, needs_config=False)


def _run_config_show(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import configure

    sys.stdout.write(configure.show(config))
    return 0


def _run_config_check(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import configure

    print(configure.check(args.file or getattr(args, "config", None)))
    return 0


# --- draw --------------------------------------------------------------------------------------


def _add_draw(subparsers: Subparsers) -> None:
    draw = _command(subparsers, "draw",
                    "the drawing app: touch Start, draw, Save PNG (the paper's §4.3.2)")
    draw.add_argument("--out", type=Path, default=Path("drawing.png"), metavar="PNG",
                      help="where Save PNG writes the drawing (default: drawing.png)")
    draw.add_argument("--calib", type=Path, metavar="FILE",
                      help="touch calibration from `hapticchat calibrate`: draw with the webcam")
    draw.add_argument("--camera", metavar="N",
                      help="touch camera (device index, video file or `synthetic`) with --calib")
    draw.add_argument("--duration", type=float, metavar="S", help="quit after S seconds")
    draw.set_defaults(run=_run_draw)


def _run_draw(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.draw import run_draw

    return run_draw(config, out=args.out, calib=args.calib, camera=args.camera,
                    duration_s=args.duration)


# --- bench: every benchmark adds its `_add_bench_X` to _BENCH --------------------------------

_BENCH: tuple[Callable[[Subparsers], None], ...] = ()


def _add_bench(subparsers: Subparsers) -> None:
    if not _BENCH:
        return
    group = _group(subparsers, "bench", "measure accuracy and speed")
    for add in _BENCH:
        add(group)


# --- front -------------------------------------------------------------------------------------

_COMMANDS: tuple[Callable[[Subparsers], None], ...] = (_add_config, _add_draw, _add_bench)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hapticchat",
        description="Haptic video chat: a webcam turns your screen into a touch screen, "
        "and a touch on the remote person runs the motors of their jacket.",
        parents=[_COMMON],
    )
    parser.add_argument("--version", action="version", version=f"hapticchat {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in _COMMANDS:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    verbose = bool(getattr(args, "verbose", False))
    logging.basicConfig(
        level=logging.DEBUG if verbose else logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s" if verbose else "%(message)s",
    )
    try:
        needs_config = getattr(args, "needs_config", True)
        config = load_config(getattr(args, "config", None)) if needs_config else Config()
        result: int = args.run(args, config)
        return result
    except HapticChatError as exc:
        if verbose:
            traceback.print_exc()
        print(str(exc), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
