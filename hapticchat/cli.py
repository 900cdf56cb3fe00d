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


# --- touch tracker: calibrate, track, bench accuracy/speed ------------------------------------


def _add_calibrate(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "calibrate", "calibrate the touch camera from a touchset")
    parser.add_argument("--touchset", type=Path, required=True, metavar="DIR",
                        help="touchset folder with the triangle capture and the references")
    parser.add_argument("--out", type=Path, required=True, metavar="FILE",
                        help="calibration YAML to write")
    parser.set_defaults(run=_run_calibrate)


def _run_calibrate(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.tracking import calibrate_touchset

    print(calibrate_touchset(config, args.touchset, args.out))
    return 0


def _add_track(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "track", "print one JSON line per located touch")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--camera", type=int, metavar="N", help="webcam device index")
    source.add_argument("--video", type=Path, metavar="FILE", help="video file")
    source.add_argument("--touchset", type=Path, metavar="DIR", help="touchset folder")
    parser.add_argument("--calib", type=Path, required=True, metavar="FILE",
                        help="calibration YAML from `hapticchat calibrate`")
    parser.set_defaults(run=_run_track)


def _run_track(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.tracking import track

    return track(config, calib=args.calib, camera=args.camera, video=args.video,
                 touchset=args.touchset)


def _add_bench_accuracy(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "accuracy", "the paper's Table 1 on a touchset")
    parser.add_argument("touchset", type=Path, metavar="DIR", help="touchset folder")
    parser.add_argument("--method", choices=("paper", "best"), default=None,
                        help="tracker method (default: tracker.method)")
    parser.add_argument("--no-continuity", action="store_true",
                        help="switch the continuity filter off")
    parser.add_argument("--no-shape", action="store_true", help="switch the shape filter off")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write the report as JSON")
    parser.add_argument("--plot", type=Path, metavar="OUT.png",
                        help="write Fig. 15-style boxplots")
    parser.set_defaults(run=_run_bench_accuracy)


def _run_bench_accuracy(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.tracking import bench_accuracy

    return bench_accuracy(config, args.touchset, method=args.method,
                          continuity=not args.no_continuity, shape=not args.no_shape,
                          json_out=args.json, plot_out=args.plot)


def _add_bench_speed(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "speed", "time the tracker's locate step on a touchset")
    parser.add_argument("touchset", type=Path, metavar="DIR", help="touchset folder")
    parser.add_argument("--method", choices=("paper", "best"), default=None,
                        help="tracker method (default: tracker.method)")
    parser.add_argument("--repeat", type=int, default=5, help="passes over the frames")
    parser.set_defaults(run=_run_bench_speed)


def _run_bench_speed(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.tracking import bench_speed

    return bench_speed(config, args.touchset, method=args.method, repeat=max(args.repeat, 1))


# --- jacket ------------------------------------------------------------------------------------


def _add_jacket(subparsers: Subparsers) -> None:
    group = _group(subparsers, "jacket", "the haptic jacket: ports, info, pulse, test, emulator")
    ports = _command(group, "ports", "list serial ports (known Arduino/USB-serial boards first)")
    ports.set_defaults(run=_run_jacket_ports, needs_config=False)
    port_help = "serial URL or path, auto, or emulator (default: jacket.port)"
    info = _command(group, "info", "open the jacket and show its HELLO and STATUS")
    info.add_argument("--port", metavar="URL", help=port_help)
    info.set_defaults(run=_run_jacket_info)
    pulse = _command(group, "pulse", "run the motors of one body box for a moment")
    pulse.add_argument("box", type=int, help="box id: 0 = face, 1..N torso boxes row-major")
    pulse.add_argument("--port", metavar="URL", help=port_help)
    pulse.add_argument("--intensity", type=float, default=1.0, metavar="F",
                       help="0.0..1.0 (capped by jacket.max_intensity)")
    pulse.add_argument("--ms", type=int, default=300, metavar="N", help="duration in ms")
    pulse.set_defaults(run=_run_jacket_pulse)
    test = _command(group, "test", "run every motor in turn and check each ACK")
    test.add_argument("--port", metavar="URL", help=port_help)
    test.set_defaults(run=_run_jacket_test)
    emulate = _command(group, "emulate", "serve the jacket emulator on a pty until Ctrl-C")
    emulate.add_argument("--tcp", type=int, metavar="PORT",
                         help="also serve socket://127.0.0.1:PORT")
    emulate.add_argument("--quiet", action="store_true", help="do not print motor changes")
    emulate.set_defaults(run=_run_jacket_emulate)


def _run_jacket_ports(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    print(jacket.ports())
    return 0


def _run_jacket_info(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    print(jacket.info(config, args.port))
    return 0


def _run_jacket_pulse(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    print(jacket.pulse(config, args.port, args.box, args.intensity, args.ms))
    return 0


def _run_jacket_test(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    print(jacket.test(config, args.port))
    return 0


def _run_jacket_emulate(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    return jacket.emulate(config, args.tcp, quiet=args.quiet)


def _add_bench_jacket(subparsers: Subparsers) -> None:
    bench = _command(subparsers, "jacket", "command -> ACK round trip of the jacket link")
    bench.add_argument("--port", metavar="URL", default="emulator-pty",
                       help="serial URL, emulator, or emulator-pty (default: a separate "
                       "emulator process on a pty paced at the baud rate)")
    bench.add_argument("--count", type=int, default=1000, metavar="N", help="PLAY commands")
    bench.set_defaults(run=_run_bench_jacket)


def _run_bench_jacket(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import jacket

    print(jacket.bench(config, args.port, args.count))
    return 0


# --- regions -----------------------------------------------------------------------------------


def _point(text: str) -> tuple[float, float]:
    try:
        fx, fy = (float(v) for v in text.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"expected FX,FY in frame coordinates, got {text!r}") from exc
    return fx, fy


def _add_regions(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "regions",
                      "find the face and the numbered body boxes on a photo, video or webcam")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("image", nargs="?", type=Path, help="a photo (PNG, JPEG, ...)")
    source.add_argument("--video", type=Path, metavar="FILE", help="a video file")
    source.add_argument("--camera", type=int, metavar="N", help="a webcam by index")
    parser.add_argument("--out", type=Path, metavar="FILE",
                        help="save the annotated last frame (.png, .jpg) "
                        "or every frame (.avi, .mp4)")
    parser.add_argument("--json", action="store_true", help="one JSON layout per frame")
    parser.add_argument("--frames", type=int, metavar="N", help="stop after N frames")
    parser.add_argument("--touch", type=_point, metavar="FX,FY",
                        help="hit-test this point (0..1 of the frame) and draw the touched box")
    parser.set_defaults(run=_run_regions)


def _run_regions(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.regions import RegionsRequest, run_regions

    request = RegionsRequest(image=args.image, video=args.video, camera=args.camera,
                             out=args.out, as_json=args.json, frames=args.frames,
                             touch=args.touch)
    return run_regions(request, config)

# --- touchset: rendered test benches ----------------------------------------------------------


def _add_touchset(subparsers: Subparsers) -> None:
    group = _group(subparsers, "touchset", "render, check and view touchsets (evaluation data)")
    render = _command(group, "render", "render a preset's touchset with the synthetic camera")
    render.add_argument("preset", help="preset name in configs/touchsets/ or a YAML path")
    render.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="new folder for the touchset")
    render.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    render.add_argument("--limit", type=int, default=None, metavar="N",
                        help="render only the first N test frames")
    render.set_defaults(run=_run_touchset_render, needs_config=False)
    check = _command(group, "check", "validate a touchset and print its summary")
    check.add_argument("dir", type=Path, help="touchset folder")
    check.set_defaults(run=_run_touchset_check, needs_config=False)
    sheet = _command(group, "sheet", "draw a contact sheet of a touchset with the truth marked")
    sheet.add_argument("dir", type=Path, help="touchset folder")
    sheet.add_argument("--out", type=Path, required=True, metavar="PNG", help="image to write")
    sheet.add_argument("--count", type=int, default=24, help="frames on the sheet (default 24)")
    sheet.set_defaults(run=_run_touchset_sheet, needs_config=False)


def _run_touchset_render(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import touchset

    print(touchset.render(args.preset, args.out, seed=args.seed, limit=args.limit))
    return 0


def _run_touchset_check(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import touchset

    print(touchset.check(args.dir))
    return 0


def _run_touchset_sheet(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps import touchset

    print(touchset.sheet(args.dir, args.out, count=args.count))
    return 0


# --- bench: every benchmark adds its `_add_bench_X` to _BENCH --------------------------------


def _add_bench_body(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "body",
                      "face detection + layout milliseconds per 640x480 frame (one core)")
    parser.add_argument("--frames", type=int, default=90, metavar="N", help="frames to time")
    parser.add_argument("--video", type=Path, metavar="FILE",
                        help="time a video file (resized to 640x480) instead of the synthetic clip")
    parser.set_defaults(run=_run_bench_body)


def _run_bench_body(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.bench_body import run_bench_body

    return run_bench_body(config.body, frames=args.frames, video=args.video)


def _add_bench_render(subparsers: Subparsers) -> None:
    bench = _command(subparsers, "render", "synthetic touch camera speed (frames/s, one core)")
    bench.add_argument("--frames", type=int, default=40, help="frames to time (default 40)")
    bench.add_argument("--preset", default="paper-desktop", help="scene preset to render")
    bench.add_argument("--fresh", action="store_true",
                       help="new screen content every frame (live video: no content cache)")
    bench.set_defaults(run=_run_bench_render, needs_config=False)


def _run_bench_render(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.bench import render

    print(render.run(args.preset, frames=args.frames, fresh=args.fresh))
    return 0


_BENCH: tuple[Callable[[Subparsers], None], ...] = (
    _add_bench_body,
    _add_bench_render,
    _add_bench_accuracy,
    _add_bench_speed,
    _add_bench_jacket,
)


def _add_bench(subparsers: Subparsers) -> None:
    if not _BENCH:
        return
    group = _group(subparsers, "bench", "measure accuracy and speed")
    for add in _BENCH:
        add(group)


# --- front -------------------------------------------------------------------------------------

_COMMANDS: tuple[Callable[[Subparsers], None], ...] = (
    _add_config,
    _add_jacket,
    _add_regions,
    _add_touchset,
    _add_calibrate,
    _add_track,
    _add_bench,
)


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
