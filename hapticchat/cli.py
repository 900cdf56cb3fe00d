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


# --- signal ------------------------------------------------------------------------------------


def _add_signal(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "signal", "run the call's signaling server")
    parser.add_argument("--host", help="address to listen on (default: from call.signal_url)")
    parser.add_argument("--port", type=int, help="port (default: from call.signal_url)")
    parser.add_argument("--open", action="store_true",
                        help="admit anyone without a room token (a trusted LAN only)")
    parser.add_argument("--secret-file", type=Path, metavar="FILE",
                        help="token secret (default: call.signal_secret_file)")
    parser.set_defaults(run=_run_signal)
    group = parser.add_subparsers(dest="signal_command", metavar="COMMAND")
    token = _command(group, "token", "print a room token signed with the server's secret")
    token.add_argument("room", help="room the token admits to")
    token.add_argument("--ttl", type=int, metavar="S", help="lifetime in seconds "
                       "(default: call.token_ttl_s)")
    token.add_argument("--secret-file", type=Path, metavar="FILE",
                       help="token secret (default: call.signal_secret_file)")
    token.set_defaults(run=_run_signal_token)


def _run_signal(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.signal import serve

    return serve(config.call, host=args.host, port=args.port, open_mode=args.open,
                 secret_file=args.secret_file)


def _run_signal_token(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.signal import make_room_token

    print(make_room_token(config.call, args.room, secret_file=args.secret_file, ttl_s=args.ttl))
    return 0


# --- touch tracker: calibrate, track, bench accuracy/speed ------------------------------------


def _add_calibrate(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "calibrate",
                      "calibrate the touch camera: live on this screen, or from a touchset")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--touchset", type=Path, metavar="DIR",
                        help="touchset folder with the triangle capture and the references")
    source.add_argument("--camera", metavar="N",
                        help="live guided calibration in the browser with this touch camera: "
                        "webcam index, video file, or `synthetic` (no webcam)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR|FILE",
                        help="where to save: a folder for method best (the captures), a YAML "
                        "file for --method paper")
    parser.add_argument("--method", choices=("paper", "best"), default=None,
                        help="tracker method to calibrate (default: tracker.method)")
    parser.set_defaults(run=_run_calibrate)


def _run_calibrate(args: argparse.Namespace, config: Config) -> int:
    if args.camera is not None:
        from hapticchat.apps.calibrate_live import run_calibrate_live

        return run_calibrate_live(config, camera=args.camera, out=args.out, method=args.method)
    from hapticchat.apps.tracking import calibrate_touchset

    print(calibrate_touchset(config, args.touchset, args.out, method=args.method))
    return 0


def _add_record(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "record",
                      "record a touchset with your webcam: touch the dots the screen shows")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR",
                        help="new folder for the touchset")
    parser.add_argument("--camera", default="0", metavar="N",
                        help="touch camera: webcam index (default 0), video file or `synthetic`")
    parser.add_argument("--background", action="append", default=[], metavar="black|IMAGE",
                        help="screen behind the test dots; repeat for several (default: black)")
    parser.add_argument("--grid-mm", type=float, default=30.0, metavar="MM",
                        help="spacing of the test dots (default 30 mm)")
    parser.add_argument("--frames-per-dot", type=int, default=1, metavar="N",
                        help="frames recorded per dot (default 1)")
    parser.add_argument("--user", default="0", help="label of the person touching (default 0)")
    parser.add_argument("--limit", type=int, metavar="N", help="only the first N dots")
    parser.set_defaults(run=_run_record)


def _run_record(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.record import run_record

    return run_record(config, out=args.out, camera=args.camera, backgrounds=args.background,
                      grid_mm=args.grid_mm, frames_per_dot=args.frames_per_dot, user=args.user,
                      limit=args.limit)


def _add_track(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "track", "print one JSON line per located touch")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--camera", type=int, metavar="N", help="webcam device index")
    source.add_argument("--video", type=Path, metavar="FILE", help="video file")
    source.add_argument("--touchset", type=Path, metavar="DIR", help="touchset folder")
    parser.add_argument("--calib", type=Path, required=True, metavar="DIR|FILE",
                        help="calibration from `hapticchat calibrate`: a folder runs the best "
                        "tracker, a YAML file the paper's")
    parser.add_argument("--displayed", type=Path, metavar="IMAGE",
                        help="what the screen shows (a still image), for the best tracker's "
                        "silhouette path (default: a touchset's own screens, else none)")
    parser.set_defaults(run=_run_track)


def _run_track(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.tracking import track

    return track(config, calib=args.calib, camera=args.camera, video=args.video,
                 touchset=args.touchset, displayed=args.displayed)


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


# --- draw --------------------------------------------------------------------------------------


def _add_draw(subparsers: Subparsers) -> None:
    draw = _command(subparsers, "draw",
                    "the drawing app: touch Start, draw, Save PNG (the paper's §4.3.2)")
    draw.add_argument("--out", type=Path, default=Path("drawing.png"), metavar="PNG",
                      help="where Save PNG writes the drawing (default: drawing.png)")
    draw.add_argument("--calib", type=Path, metavar="DIR|FILE",
                      help="touch calibration from `hapticchat calibrate`: draw with the webcam")
    draw.add_argument("--camera", metavar="N",
                      help="touch camera (device index, video file or `synthetic`) with --calib")
    draw.add_argument("--duration", type=float, metavar="S", help="quit after S seconds")
    draw.set_defaults(run=_run_draw)


def _run_draw(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.draw import run_draw

    return run_draw(config, out=args.out, calib=args.calib, camera=args.camera,
                    duration_s=args.duration)
# --- call --------------------------------------------------------------------------------------


def _add_call(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "call", "join a room and hold a haptic video call")
    parser.add_argument("--room", help="room name (default: call.room)")
    parser.add_argument("--signal", metavar="URL", help="signaling WebSocket URL "
                        "(default: call.signal_url)")
    parser.add_argument("--token", help="room token from `hapticchat signal token ROOM`")
    parser.add_argument("--touch-camera", metavar="N",
                        help="the touch webcam (index or video file); needs --calib and --ui")
    parser.add_argument("--calib", type=Path, metavar="DIR|FILE",
                        help="the touch camera's calibration (from `hapticchat calibrate`: a "
                        "folder for the best tracker, a YAML file for the paper's)")
    parser.add_argument("--chat-camera", default="0", metavar="N",
                        help="the chat webcam: index, video file, frame folder, or demo")
    parser.add_argument("--jacket", metavar="URL|emulator|simavr|none",
                        help="your jacket (default: jacket.port)")
    parser.add_argument("--duration", type=float, metavar="S", help="hang up after S seconds")
    parser.add_argument("--loopback", action="store_true",
                        help="ICE on 127.0.0.1 only (both peers on this machine)")
    parser.add_argument("--ui", action="store_true",
                        help="show the call full-screen in the browser; touch it with the mouse")
    parser.set_defaults(run=_run_call)


def _run_call(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.call import CallOptions, run_call

    return run_call(config, CallOptions(
        room=args.room or config.call.room, signal_url=args.signal or config.call.signal_url,
        token=args.token if args.token is not None else config.call.token,
        touch_camera=args.touch_camera, calib=args.calib, chat_camera=args.chat_camera,
        jacket=args.jacket or config.jacket.port, duration_s=args.duration,
        loopback=args.loopback, ui=args.ui))


# --- demo --------------------------------------------------------------------------------------


def _add_demo(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "demo",
                      "a complete haptic call on this machine: two peers, a scripted finger, "
                      "the jacket emulator")
    parser.add_argument("--duration", type=float, default=20.0, metavar="S",
                        help="seconds of touching (default 20)")
    parser.add_argument("--json", action="store_true",
                        help="end with one JSON summary line on stdout")
    parser.add_argument("--jacket", default="emulator", metavar="KIND",
                        help="B's jacket: emulator (default), simavr (the real firmware in "
                        "simavr), a serial URL, or none")
    parser.add_argument("--touch", choices=("tracker", "truth"), default="tracker",
                        help="A's touches: tracker (default: the rendered touch camera and "
                        "the tracker) or truth (the renderer's ground truth, for slow machines)")
    parser.add_argument("--ui", action="store_true",
                        help="open A's call view in the browser: B full-screen with the regions")
    parser.set_defaults(run=_run_demo)


def _run_demo(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.demo import DemoOptions, run_demo

    return run_demo(config, DemoOptions(duration_s=args.duration, as_json=args.json,
                                        jacket=args.jacket, touch=args.touch, ui=args.ui))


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


def _add_bench_call(subparsers: Subparsers) -> None:
    parser = _command(subparsers, "call",
                      "touch-to-jacket-ACK latency, video fps both ways, CPU per peer (loopback)")
    parser.add_argument("--duration", type=float, default=10.0, metavar="S",
                        help="seconds of call to measure (default 10)")
    parser.add_argument("--jacket", default="emulator", metavar="KIND",
                        help="B's jacket: emulator (default), simavr, a serial URL, or none")
    parser.add_argument("--json", action="store_true", help="one JSON line")
    parser.set_defaults(run=_run_bench_call)


def _run_bench_call(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.bench_call import run_bench_call

    return run_bench_call(config, duration_s=args.duration, jacket=args.jacket,
                          as_json=args.json)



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


def _add_bench_ui(subparsers: Subparsers) -> None:
    bench = _command(subparsers, "ui", "call view video path in headless Chromium (fps, latency)")
    bench.add_argument("--seconds", type=float, default=5.0, help="how long to stream (default 5)")
    bench.add_argument("--fps", type=float, default=30.0, help="frames put per second (default 30)")
    bench.add_argument("--chromium", type=Path, default=Path("/usr/bin/chromium"), metavar="PATH",
                       help="Chromium executable (default /usr/bin/chromium)")
    bench.add_argument("--json", action="store_true", help="print one JSON line")
    bench.set_defaults(run=_run_bench_ui)


def _run_bench_ui(args: argparse.Namespace, config: Config) -> int:
    from hapticchat.apps.bench_ui import run_bench_ui

    return run_bench_ui(config, chromium=args.chromium, seconds=args.seconds, fps=args.fps,
                        as_json=args.json)


_BENCH: tuple[Callable[[Subparsers], None], ...] = (
    _add_bench_body,
    _add_bench_render,
    _add_bench_ui,
    _add_bench_accuracy,
    _add_bench_speed,
    _add_bench_call,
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
    _add_draw,
    _add_calibrate,
    _add_record,
    _add_track,
    _add_signal,
    _add_call,
    _add_demo,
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
