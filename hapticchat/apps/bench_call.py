"""`hapticchat bench call`: touch-to-jacket-ACK latency, video fps both ways, CPU per peer.

The bench runs the signaling server itself and each peer in its own process
(`python -m hapticchat.apps.bench_call peer ...`), so CPU time is measured per peer. Peer B (the
wearer) sends the demo clip and drives the jacket; peer A (the toucher) sends a still, runs body
regions on B's video as the real app does, and touches boxes in strokes at 30 Hz. The latency is
B's time of the jacket's acknowledgement minus A's stamp on the touch: both processes read the
same system-wide monotonic clock, so the difference is meaningful on one machine.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import os
import resource
import subprocess
import sys
import time
from typing import Any

from hapticchat import clock
from hapticchat.apps.callparts import RemoteRegions
from hapticchat.apps.demo import _percentile, toucher_image
from hapticchat.apps.media import demo_clip
from hapticchat.apps.signal import start_server
from hapticchat.apps.wearer import open_wearer
from hapticchat.call import (
    CallPeer,
    LocalVideo,
    WebSocketSignaling,
    restrict_ice_to_loopback,
)
from hapticchat.config import load_config
from hapticchat.errors import CallError
from hapticchat.paths import project_root
from hapticchat.settings import CallSettings, Config

__all__ = ["run_bench_call"]

_ROOM = "bench"


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


async def _peer(role: str, url: str, duration_s: float, jacket: str, config: Config
                ) -> dict[str, Any]:
    restrict_ice_to_loopback()
    settings = CallSettings(**{**config.call.__dict__, "ice_servers": (),
                               "haptics_accept": "always"})
    wearer = await open_wearer(jacket, config) if role == "wearer" else None
    video = LocalVideo(demo_clip() if role == "wearer" else toucher_image(),
                       width_px=settings.video_width_px, height_px=settings.video_height_px,
                       fps=settings.video_fps)
    peer = CallPeer(lambda: WebSocketSignaling(url, _ROOM), settings, video=video,
                    sink=wearer.sink if wearer else None,
                    caps=wearer.caps if wearer else None, name=role)
    task = asyncio.create_task(peer.run())
    await asyncio.wait_for(peer.connected.wait(), 30)
    cpu0, wall0 = _cpu_s(), time.monotonic()
    frames0 = peer.remote.frames
    regions = None
    if role == "toucher":
        regions = RemoteRegions(peer, config.body)
        regions.start()
        end_ms = clock.now_ms() + duration_s * 1000 - 300
        boxes = (0, 1, 5)
        stroke = 0
        while clock.now_ms() < end_ms:
            box = boxes[stroke % len(boxes)]
            for i in range(15):  # 0.5 s at 30 Hz
                peer.touch("down" if i == 0 else "move", box, 0.5, 0.5)
                await asyncio.sleep(1 / 30)
            peer.touch("up", None, 0.5, 0.5)
            stroke += 1
            await asyncio.sleep(0.2)
        await asyncio.sleep(0.3)
    else:
        await asyncio.sleep(duration_s)
    wall_s = time.monotonic() - wall0
    cpu_s = _cpu_s() - cpu0
    frames = peer.remote.frames - frames0
    if regions is not None:
        await regions.close()
    await peer.close()
    with contextlib.suppress(asyncio.CancelledError, asyncio.TimeoutError):
        await asyncio.wait_for(task, 10)
    if wearer is not None:
        await wearer.close()
    return {"role": role, "cpu_pct": 100.0 * cpu_s / wall_s, "recv_fps": frames / wall_s,
            "ack_ms": peer.stats.ack_ms, "touches_sent": peer.stats.touches_sent,
            "dropped": peer.stats.dropped_total,
            "regions_hz": (regions.updates / wall_s) if regions is not None else 0.0}


def _spawn(role: str, url: str, duration_s: float, jacket: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "hapticchat.apps.bench_call", "peer", role, url,
         str(duration_s), jacket], cwd=project_root(), stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(project_root())})


async def _bench(config: Config, duration_s: float, jacket: str) -> dict[str, Any]:
    runner = await start_server(config.call, host="127.0.0.1", port=0, secret=None)
    try:
        url = f"ws://127.0.0.1:{runner.addresses[0][1]}/ws"
        print(f"bench call: two peer processes, {duration_s:g} s, jacket {jacket} ...",
              file=sys.stderr, flush=True)
        procs = [_spawn("wearer", url, duration_s, jacket), _spawn("toucher", url, duration_s,
                                                                   jacket)]
        outputs = await asyncio.gather(*(asyncio.to_thread(p.communicate, timeout=duration_s
                                                           + 60) for p in procs))
    finally:
        await runner.cleanup()
    results = {}
    for proc, (stdout, _) in zip(procs, outputs, strict=True):
        if proc.returncode != 0 or not stdout.strip():
            raise CallError(f"bench call: a peer process failed (exit {proc.returncode})")
        data = json.loads(stdout.strip().splitlines()[-1])
        results[data["role"]] = data
    acks = sorted(results["wearer"]["ack_ms"])
    return {
        "touch_to_ack_ms": {"p50": round(_percentile(acks, 50), 2),
                            "p95": round(_percentile(acks, 95), 2), "n": len(acks)},
        "video_fps": {"a_to_b": round(results["wearer"]["recv_fps"], 1),
                      "b_to_a": round(results["toucher"]["recv_fps"], 1)},
        "cpu_pct": {"toucher": round(results["toucher"]["cpu_pct"], 1),
                    "wearer": round(results["wearer"]["cpu_pct"], 1)},
        "regions_hz": round(results["toucher"]["regions_hz"], 1),
        "dropped": results["wearer"]["dropped"],
        "jacket": jacket,
    }


def run_bench_call(config: Config, *, duration_s: float, jacket: str, as_json: bool) -> int:
    result = asyncio.run(_bench(config, duration_s, jacket))
    if as_json:
        print(json.dumps(result))
        return 0
    lat, fps, cpu = result["touch_to_ack_ms"], result["video_fps"], result["cpu_pct"]
    print(f"touch -> jacket ACK: p50 {lat['p50']} ms, p95 {lat['p95']} ms over {lat['n']} "
          f"touch samples (target p95 <= 20 ms)")
    print(f"video 640x480 VP8: A->B {fps['a_to_b']} fps, B->A {fps['b_to_a']} fps "
          "(target >= 25)")
    print(f"CPU: toucher {cpu['toucher']} %, wearer {cpu['wearer']} % of one core "
          f"(regions {result['regions_hz']} Hz on the toucher)")
    return 0


def _main() -> int:
    parser = argparse.ArgumentParser(prog="python -m hapticchat.apps.bench_call")
    sub = parser.add_subparsers(dest="command", required=True)
    peer = sub.add_parser("peer")
    peer.add_argument("role", choices=("wearer", "toucher"))
    peer.add_argument("url")
    peer.add_argument("duration", type=float)
    peer.add_argument("jacket")
    args = parser.parse_args()
    result = asyncio.run(_peer(args.role, args.url, args.duration, args.jacket, load_config()))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
