"""Measure the firmware's timing in simavr: frame end -> pin on, lease end -> pin off, ACK.

`python -m firmware_protocol.sim.measure [--runs N] [--lease-ms L]` builds the release firmware
and the harness, runs the ELF, and sends N PLAYs (intensity 255, one motor each, lease L) over the
pty, one at a time. From the harness's log, in simulated microseconds, per PLAY:
- on: the frame's last byte read by the firmware (its 0x00) -> the motor pin high;
- off: frame end + lease -> the pin low. The device ends a lease at its millisecond counter
  value t + L, t being the counter when the frame was handled, so this lies in about (-1, 0] ms;
- ack: frame end -> the ACK's delimiter written to the UART.
It prints min / p50 / p95 / max of each, the stack high-water mark, the harness's worst lag
behind real time and the host CPU it used. Stdlib only: the pty is opened with os.open.
"""

from __future__ import annotations

import argparse
import os
import resource
import select
import statistics
import sys
import time
import tty

from ..codec import DecodedFrame, FrameDecoder, encode_frame
from ..messages import Ack, Direction, HelloRequest, MotorIntensity, Play
from .runner import SimulatedJacket, build_firmware, build_harness

__all__ = ["main"]


def _read_frame(fd: int, decoder: FrameDecoder, seq: int, timeout_s: float) -> DecodedFrame:
    """The next intact frame with `seq` (the answer to our frame); others are skipped."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.01)
        if ready:
            for item in decoder.feed(os.read(fd, 256)):
                if isinstance(item, DecodedFrame) and item.seq == seq:
                    return item
    raise TimeoutError(f"no answer to seq {seq} from the simulated jacket")


def _ack_after(sim: SimulatedJacket, t_us: int) -> int:
    """When the firmware wrote the first frame delimiter after t_us (waiting for its log)."""
    sim.wait_for(lambda: any(t >= t_us for t in sim.tx_end_us), 2.0, "the ACK's delimiter")
    return min(t for t in sim.tx_end_us if t >= t_us)


def _stats(name: str, values_us: list[int]) -> str:
    ordered = sorted(values_us)
    p95 = ordered[min(len(ordered) - 1, round(0.95 * (len(ordered) - 1)))]
    return (f"{name:<30} min {ordered[0] / 1000:6.3f}  p50 {statistics.median(ordered) / 1000:6.3f}"
            f"  p95 {p95 / 1000:6.3f}  max {ordered[-1] / 1000:6.3f} ms  (n={len(ordered)})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m firmware_protocol.sim.measure",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=40, help="PLAY commands to time")
    parser.add_argument("--lease-ms", type=int, default=30, help="lease of each PLAY")
    args = parser.parse_args(argv)
    elf = build_firmware()
    harness = build_harness()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall_start = time.monotonic()
    with SimulatedJacket(elf, harness) as sim:
        sim.wait_booted()
        fd = os.open(sim.port, os.O_RDWR | os.O_NOCTTY)
        try:
            tty.setraw(fd)
            decoder = FrameDecoder(Direction.TO_HOST)
            os.write(fd, b"\x00" + encode_frame(HelloRequest(), 200))  # skips the boot HELLO
            _read_frame(fd, decoder, 200, 2.0)
            on_us: list[int] = []
            off_us: list[int] = []
            ack_us: list[int] = []
            for run in range(args.runs):
                motor = run % 4
                seq = run % 200 + 1
                mark = sim.rx_mark()
                os.write(fd, encode_frame(Play(args.lease_ms, (MotorIntensity(motor, 255),)), seq))
                reply = _read_frame(fd, decoder, seq, 2.0)
                if reply.message != Ack(seq, 0):
                    print(f"unexpected answer {reply}", file=sys.stderr)
                    return 1
                t_frame = sim.rx_end_since(mark)
                sim.wait_sim_us(t_frame + (args.lease_ms + 5) * 1000)
                events = [e for e in sim.events_for(motor) if e.t_us >= t_frame]
                if len(events) != 2 or events[0].level != 1 or events[1].level != 0:
                    print(f"run {run}: unexpected pin events {events}", file=sys.stderr)
                    return 1
                on_us.append(events[0].t_us - t_frame)
                off_us.append(events[1].t_us - (t_frame + args.lease_ms * 1000))
                ack_us.append(_ack_after(sim, t_frame) - t_frame)
                print(f"\rrun {run + 1}/{args.runs}", end="", file=sys.stderr, flush=True)
            print(file=sys.stderr)
        finally:
            os.close(fd)
        info = sim.close() or {}
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (cpu_after.ru_utime + cpu_after.ru_stime) - (cpu_before.ru_utime + cpu_before.ru_stime)
    simulated_s = info.get("t_us", 0) / 1e6
    print(_stats("frame end -> pin on", on_us))
    print(_stats("frame end + lease -> pin off", off_us))
    print(_stats("frame end -> ACK written", ack_us))
    print(f"{'stack high-water mark':<30} {info.get('stack_peak_bytes')} B")
    print(f"{'harness worst lag behind wall':<30} {info.get('max_lag_us', 0) / 1000:.1f} ms")
    print(f"{'harness host CPU':<30} {cpu_s:.2f} s for {simulated_s:.2f} s simulated "
          f"({time.monotonic() - wall_start:.2f} s wall)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
