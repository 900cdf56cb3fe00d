"""Property tests: random bytes never crash the receiver or forge a frame; messages round-trip.

The corruption tests run derandomized: a 16-bit CRC lets about one corrupted frame in 65536
through, so a random run could (rarely) fail for a reason the protocol accepts; a fixed example
set fails only when the code changes.
"""

from __future__ import annotations

from collections import Counter

from hypothesis import given, settings
from hypothesis import strategies as st

from firmware_protocol import (
    MAX_ENCODED,
    Ack,
    DecodedFrame,
    Device,
    DeviceConfig,
    Direction,
    FrameDecoder,
    FrameError,
    Hello,
    HelloRequest,
    Message,
    MotorIntensity,
    Nak,
    Ping,
    Play,
    Pong,
    Status,
    StatusRequest,
    Stop,
    cobs_decode,
    cobs_encode,
    decode_frame,
    encode_frame,
)

u8 = st.integers(0, 0xFF)
u16 = st.integers(0, 0xFFFF)
token = st.binary(max_size=4)
pairs = st.lists(st.builds(MotorIntensity, u8, u8), min_size=1, max_size=12).map(tuple)

TO_DEVICE_MESSAGES: st.SearchStrategy[Message] = st.one_of(
    st.just(HelloRequest()), st.builds(Ping, token), st.builds(Play, u16, pairs),
    st.builds(Stop, u8), st.just(StatusRequest()),
)
TO_HOST_MESSAGES: st.SearchStrategy[Message] = st.one_of(
    st.builds(Hello, u8, u8, u8, u8, u16, u16, u8, u8, u16), st.builds(Pong, token),
    st.builds(Ack, u8, u8), st.builds(Nak, u8, u8),
    st.builds(Status, st.integers(0, 0xFFFFFFFF), u16, u16, u16, u8),
)
MESSAGES = st.one_of(TO_DEVICE_MESSAGES, TO_HOST_MESSAGES)


@given(st.binary(max_size=600))
def test_cobs_round_trip(data: bytes) -> None:
    encoded = cobs_encode(data)
    assert 0 not in encoded
    assert len(encoded) <= len(data) + 1 + len(data) // 254
    assert cobs_decode(encoded) == data


@given(MESSAGES, u8)
def test_message_round_trip(message: Message, seq: int) -> None:
    assert type(message).parse(bytes(message)) == message
    wire = encode_frame(message, seq)
    assert len(wire) <= MAX_ENCODED + 1 and wire[-1] == 0 and 0 not in wire[:-1]
    assert decode_frame(wire[:-1], message.DIRECTION) == DecodedFrame(seq, message)


@given(st.lists(st.tuples(TO_DEVICE_MESSAGES, u8), max_size=8), st.data())
def test_stream_in_any_chunking_gives_every_frame_in_order(
    sent: list[tuple[Message, int]], data: st.DataObject
) -> None:
    stream = b"".join(encode_frame(m, s) for m, s in sent)
    cuts = sorted(data.draw(st.lists(st.integers(0, len(stream)), max_size=10)))
    decoder = FrameDecoder(Direction.TO_DEVICE)
    got: list[DecodedFrame | FrameError] = []
    for start, end in zip([0, *cuts], [*cuts, len(stream)], strict=True):
        got += decoder.feed(stream[start:end])
    assert got == [DecodedFrame(s, m) for m, s in sent]


@given(st.lists(st.binary(max_size=80), max_size=6), st.sampled_from(list(Direction)))
def test_random_bytes_never_crash_and_anything_accepted_is_canonical(
    chunks: list[bytes], direction: Direction
) -> None:
    decoder = FrameDecoder(direction)
    segment_bytes = bytearray()
    for chunk in chunks:
        for item in decoder.feed(chunk):
            if isinstance(item, DecodedFrame):
                # Accepted means: exactly the bytes an encoder makes for that frame.
                assert encode_frame(item.message, item.seq) in bytes(segment_bytes) + chunk
                assert item.message.DIRECTION is direction
            else:
                assert item.dropped == (item.seq is None)
        assert decoder.pending <= MAX_ENCODED
        segment_bytes += chunk


corruption = st.tuples(st.sampled_from(["flip", "drop", "insert", "duplicate"]),
                       st.integers(0, 10_000), st.integers(0, 0xFF))


@settings(derandomize=True, max_examples=300)
@given(st.lists(st.tuples(TO_DEVICE_MESSAGES, u8), min_size=1, max_size=10),
       st.lists(corruption, min_size=1, max_size=6))
def test_corrupted_stream_never_yields_a_frame_that_was_not_sent(
    sent: list[tuple[Message, int]], damage: list[tuple[str, int, int]]
) -> None:
    stream = bytearray(b"".join(encode_frame(m, s) for m, s in sent))
    for op, where, value in damage:
        i = where % len(stream) if stream else 0
        if op == "flip" and stream:
            stream[i] ^= 1 << (value % 8)
        elif op == "drop" and stream:
            del stream[i]
        elif op == "insert":
            stream.insert(i, value)
        elif op == "duplicate" and stream:
            stream.insert(i, stream[i])
    got = Counter(
        (item.seq, item.message)
        for item in FrameDecoder(Direction.TO_DEVICE).feed(bytes(stream))
        if isinstance(item, DecodedFrame)
    )
    assert not got - Counter((s, m) for m, s in sent)


CFG = DeviceConfig(motor_count=6, max_lease_ms=300, link_watchdog_ms=200, max_active=3,
                   max_on_ms=900)
small_pairs = st.lists(st.builds(MotorIntensity, st.integers(0, 7), st.sampled_from([0, 1, 255])),
                       min_size=1, max_size=5).map(tuple)
device_input = st.one_of(
    st.builds(lambda m, s: encode_frame(m, s),
              st.one_of(st.builds(Play, st.integers(0, 400), small_pairs),
                        st.builds(Stop, st.sampled_from([0, 3, 5, 6, 0xFF])),
                        st.just(Ping()), st.just(HelloRequest())),
              st.integers(0, 5)),
    st.binary(max_size=12),
)


@given(st.lists(st.tuples(st.integers(0, 150), device_input), max_size=40))
def test_device_limits_hold_under_any_input(steps: list[tuple[int, bytes]]) -> None:
    device = Device(CFG)
    device.boot(0)
    t_ms = 0
    last_rx = 0
    probe = FrameDecoder(Direction.TO_DEVICE)
    for dt, data in steps:
        t_ms += dt
        intact = sum(1 for item in probe.feed(data)
                     if isinstance(item, DecodedFrame) or not item.dropped)
        answers = FrameDecoder(Direction.TO_HOST).feed(device.feed(data, t_ms))
        assert len(answers) == intact and all(isinstance(a, DecodedFrame) for a in answers)
        if intact:
            last_rx = t_ms
        running = [m for m in device.motors if m.running]
        assert len(running) <= CFG.max_active
        for motor in running:
            assert motor.lease_end_ms is not None and motor.on_since_ms is not None
            assert t_ms < motor.lease_end_ms <= t_ms + CFG.max_lease_ms
            assert motor.lease_end_ms - motor.on_since_ms <= CFG.max_on_ms
        assert not running or t_ms < last_rx + CFG.link_watchdog_ms
