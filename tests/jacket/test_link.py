"""HostLink, the driver's protocol logic, step by step in virtual time."""

from __future__ import annotations

import itertools

from firmware_protocol import (
    Ack,
    AckStatus,
    DecodedFrame,
    Device,
    DeviceConfig,
    Direction,
    FrameDecoder,
    HelloRequest,
    Message,
    MotorIntensity,
    Ping,
    Play,
    Stop,
    encode_frame,
)
from hapticchat.jacket.emulator import JacketEmulator
from hapticchat.jacket.link import (
    CommandDone,
    Connected,
    DeviceRebooted,
    HandshakeFailed,
    HostLink,
    LinkLost,
    LinkState,
    LinkTiming,
    Outcome,
)
from hapticchat.jacket.virtual import VirtualWire

PLAY = Play(100, (MotorIntensity(1, 99),))


def sent(data: bytes) -> list[tuple[int, Message]]:
    return [(f.seq, f.message) for f in FrameDecoder(Direction.TO_DEVICE).feed(data)
            if isinstance(f, DecodedFrame)]


def ready(watchdog_ms: int = 500) -> tuple[HostLink, Device]:
    link, device = HostLink(LinkTiming()), Device(DeviceConfig(link_watchdog_ms=watchdog_ms))
    hello = device.boot(0)
    link.start(0)
    device.feed(link.take_output(), 0)
    link.receive(hello, 1)
    assert link.state is LinkState.READY and isinstance(link.take_events()[0], Connected)
    return link, device


def results(link: HostLink) -> list[CommandDone]:
    return [e for e in link.take_events() if isinstance(e, CommandDone)]


def test_handshake_flushes_then_asks_for_hello_with_backoff_until_timeout() -> None:
    link = HostLink(LinkTiming(hello_timeout_ms=1000))
    link.start(0)
    first = link.take_output()
    assert first[0] == 0 and [type(m) for _, m in sent(first)] == [HelloRequest]
    times = []
    for t in range(1, 1001):
        link.poll(t)
        if link.take_output():
            times.append(t)
    assert times == [100, 300, 700]  # 100, 200, 400 ms apart
    assert [type(e) for e in link.take_events()] == [HandshakeFailed]
    assert link.state is LinkState.IDLE


def test_unanswered_command_is_sent_three_times_identically_then_reported() -> None:
    link, _ = ready()
    ticket = link.submit(PLAY, 10)
    frames = [link.take_output()]
    for t in range(11, 80):
        link.poll(t)
        out = link.take_output()
        if out:
            frames.append(out)
            assert t in (30, 50)
    assert frames == [frames[0]] * 3  # byte for byte: the same seq
    (done,) = results(link)
    assert done.ticket == ticket and done.result.outcome is Outcome.NO_ACK
    assert done.result.tries == 3


def test_lost_ack_is_retransmitted_and_acknowledged_as_duplicate_not_run_twice() -> None:
    link, device = ready()
    link.submit(PLAY, 10)
    device.feed(link.take_output(), 11)  # executed; its ACK is lost
    link.poll(30)
    reply = device.feed(link.take_output(), 31)
    link.receive(reply, 32)
    (done,) = results(link)
    assert done.result.ok and done.result.ack_status is AckStatus.DUPLICATE
    assert done.result.tries == 2 and done.result.round_trip_ms == 22
    changes = device.take_changes()
    assert [(c.motor, c.intensity) for c in changes] == [(1, 99)]  # ran once


def test_stale_ack_of_the_previous_command_is_not_taken_for_the_current_one() -> None:
    link, device = ready()
    link.submit(PLAY, 10)
    first = device.feed(link.take_output(), 11)
    link.receive(first, 12)
    assert results(link)[0].result.ok
    link.submit(Stop(1), 13)
    seq = sent(link.take_output())[0][0]
    link.receive(encode_frame(Ack(seq - 1, 0), seq - 1), 14)  # a late duplicate ACK
    assert results(link) == [] and link.stats.stale_answers == 1


def test_idle_link_pings_every_third_of_the_firmware_watchdog() -> None:
    link, device = ready(watchdog_ms=300)
    pings = []
    for t in range(2, 400):
        link.poll(t)
        out = link.take_output()
        pings += [t for _, m in sent(out) if isinstance(m, Ping)]
        if out:
            link.receive(device.feed(out, t), t)  # the device answers PONG
    assert pings == [100, 200, 300]  # the last frame before was the HELLO request at 0
    assert link.state is LinkState.READY


def test_a_silent_device_is_reported_lost_and_fails_the_command() -> None:
    link, _ = ready()
    link.submit(PLAY, 990)
    link.poll(1001)
    events = link.take_events()
    assert any(isinstance(e, LinkLost) for e in events)
    (done,) = [e for e in events if isinstance(e, CommandDone)]
    assert done.result.outcome is Outcome.DISCONNECTED
    assert link.submit(PLAY, 1002) and results(link)[0].result.detail == "jacket not connected"


def test_stop_all_gives_up_on_the_command_in_flight_and_sends_stop_now() -> None:
    link, _ = ready()
    link.submit(PLAY, 10)
    link.submit(Play(100, (MotorIntensity(2, 1),)), 10)
    link.take_output()
    link.stop_all(12)
    assert [type(m) for _, m in sent(link.take_output())] == [Stop]
    outcomes = [e.result.outcome for e in results(link)]
    assert outcomes == [Outcome.SUPERSEDED, Outcome.SUPERSEDED]


def test_hold_renews_at_half_the_lease_and_release_turns_its_motors_off() -> None:
    link, device = ready()
    link.hold("t", {3: 50, 4: 60}, 200, 10)
    plays = []
    for t in range(10, 700):
        if t == 500:
            link.release("t", t)
        link.poll(t)
        out = link.take_output()
        if out:
            plays += [(t, m) for _, m in sent(out) if isinstance(m, Play)]
            link.receive(device.feed(out, t), t)
    assert [t for t, _ in plays] == [10, 110, 210, 310, 410, 500]
    assert plays[-1][1].pairs == (MotorIntensity(3, 0), MotorIntensity(4, 0))
    assert device.active_mask() == 0 and link.stats.commands_failed == 0


def test_unsolicited_hello_means_the_board_rebooted_and_holds_are_sent_again() -> None:
    link, device = ready()
    link.hold("t", {2: 10}, 1000, 5)
    link.receive(device.feed(link.take_output(), 5), 6)
    link.receive(device.boot(50), 51)
    assert any(isinstance(e, DeviceRebooted) for e in link.take_events())
    assert [m for _, m in sent(link.take_output())] == [Play(1000, (MotorIntensity(2, 10),))]


def test_a_play_that_waited_is_sent_with_the_wait_taken_off_its_lease() -> None:
    link, _ = ready()
    link.submit(PLAY, 30, issued_ms=10)  # the caller asked 20 ms before the link got to it
    assert [m for _, m in sent(link.take_output())] == [Play(80, PLAY.pairs)]
    link.stop_all(31)
    link.take_events()
    link.submit(PLAY, 300, issued_ms=150)
    (done,) = [e for e in results(link) if e.result.command == PLAY]
    assert done.result.outcome is Outcome.EXPIRED


def test_no_retransmission_later_than_45_ms_after_the_first_try() -> None:
    link, _ = ready()
    link.submit(PLAY, 10)
    link.take_output()
    link.poll(30)  # on time: second try
    assert link.take_output()
    link.poll(70)  # the thread ran late: a third try now could end the lease 60 ms late
    assert not any(isinstance(m, Play) for _, m in sent(link.take_output()))
    (done,) = results(link)
    assert done.result.outcome is Outcome.NO_ACK and "too late" in done.result.detail


def test_a_hold_longer_than_the_on_time_cap_pauses_briefly_instead_of_being_refused() -> None:
    wire: VirtualWire | None = None
    config = DeviceConfig(max_lease_ms=500, max_on_ms=1500)
    emulator = JacketEmulator(config, clock_ms=lambda: wire.clock_ms() if wire else 0.0)
    link = HostLink(LinkTiming())
    wire = VirtualWire(link, emulator)
    wire.boot_and_connect()
    start = wire.t_ms
    link.hold("t", {5: 200}, 400, wire.t_ms)
    wire.run_for(5000)
    link.release("t", wire.t_ms)
    wire.run_for(100)
    intervals = emulator.timeline.intervals(5)
    assert all(i.end_ms is not None and i.end_ms - i.start_ms <= 1500 for i in intervals)
    gaps = [b.start_ms - (a.end_ms or 0) for a, b in itertools.pairwise(intervals)]
    # 5 s of holding at a 1.5 s cap: runs of just under 1.5 s with a pause of about 50 ms
    assert len(intervals) == 4 and all(1 <= gap <= 60 for gap in gaps), (intervals, gaps)
    assert intervals[0].start_ms - start <= 5  # 1 ms latency each way + the bytes
    assert all(i.end_ms is not None and i.end_ms - i.start_ms >= 1300 for i in intervals[:-1])
    assert link.stats.on_time_refusals == 0 and link.stats.commands_failed == 0
    assert not [e for e in wire.events if type(e).__name__ == "HoldFailed"]
