"""CRC, COBS and frame checks against catalogue values and the spec's order of checks."""

from __future__ import annotations

import pytest

from firmware_protocol import (
    CRC_CHECK,
    MAX_ENCODED,
    Ack,
    Direction,
    DropReason,
    FrameDecoder,
    FrameError,
    FramingError,
    Hello,
    MessageError,
    MotorIntensity,
    NakCode,
    Ping,
    Play,
    ProtocolError,
    Stop,
    cobs_decode,
    cobs_encode,
    crc16_mcrf4xx,
    decode_frame,
    encode_frame,
    encode_raw,
)


def test_crc_catalogue_check_values() -> None:
    assert crc16_mcrf4xx(b"123456789") == 0x6F91 == CRC_CHECK
    # CRC-16/X-25 is the same register with a final XOR of 0xFFFF; its check value is 0x906E.
    assert crc16_mcrf4xx(b"123456789") ^ 0xFFFF == 0x906E
    # Incremental use gives the same result (the firmware updates byte by byte).
    assert crc16_mcrf4xx(b"6789", crc16_mcrf4xx(b"12345")) == 0x6F91


@pytest.mark.parametrize(
    ("raw", "encoded"),
    [
        ("00", "0101"),
        ("0000", "010101"),
        ("11220033", "0311220233"),
        ("11223344", "0511223344"),
        ("11000000", "0211010101"),
        ("", "01"),
    ],
)
def test_cobs_known_examples(raw: str, encoded: str) -> None:
    assert cobs_encode(bytes.fromhex(raw)).hex() == encoded
    assert cobs_decode(bytes.fromhex(encoded)).hex() == raw


def test_cobs_254_byte_blocks() -> None:
    run = bytes(range(1, 255))
    assert cobs_encode(run) == b"\xff" + run
    assert cobs_encode(run + b"\xff") == b"\xff" + run + b"\x02\xff"
    assert cobs_encode(b"\x00" + run) == b"\x01\xff" + run
    for data in (run, run + b"\xff", b"\x00" + run):
        assert cobs_decode(cobs_encode(data)) == data


@pytest.mark.parametrize("encoded", ["051122", "00", "0211ff", "021100"])
def test_cobs_rejects_broken(encoded: str) -> None:
    with pytest.raises(FramingError) as info:
        cobs_decode(bytes.fromhex(encoded))
    assert info.value.reason is DropReason.BAD_COBS


def test_frame_layout_and_seeded_crc() -> None:
    wire = encode_frame(Ping(), 0)
    assert wire[-1] == 0 and 0 not in wire[:-1]
    frame = cobs_decode(wire[:-1])
    assert frame[:2] == b"\x12\x00"  # version 1, type 2; seq 0
    crc = frame[2] | frame[3] << 8
    assert crc == crc16_mcrf4xx(b"\x12\x00\xa7")  # the seed byte follows the frame, unsent
    assert crc != crc16_mcrf4xx(b"\x12\x00")
    # The worked example in PROTOCOL.md.
    assert (crc, wire.hex()) == (0xD8AB, "021203abd800")


def test_play_payload_is_little_endian_pairs() -> None:
    play = Play(0x1234, (MotorIntensity(2, 180), MotorIntensity(0, 0)))
    assert bytes(play) == bytes([0x34, 0x12, 2, 180, 0, 0])
    assert Play.parse(bytes(play)) == play


def test_checks_run_in_the_spec_order() -> None:
    def reason(segment: bytes, direction: Direction = Direction.TO_DEVICE) -> object:
        with pytest.raises(ProtocolError) as info:
            decode_frame(segment, direction)
        err = info.value
        return err.reason if isinstance(err, FramingError) else (err.code, err.seq)  # type: ignore[attr-defined]

    assert reason(bytes([1] * 34)) is DropReason.TOO_LONG
    assert reason(b"\x05\x11") is DropReason.BAD_COBS
    assert reason(b"\x04\x11\x22\x33") is DropReason.TOO_SHORT
    wire = bytearray(encode_raw(0x24, 9, b""))  # version 2 with a correct CRC
    assert reason(bytes(wire[:-1])) == (NakCode.BAD_VERSION, 9)
    wire[-2] ^= 1  # now the CRC is wrong too: CRC wins, silent drop
    assert reason(bytes(wire[:-1])) is DropReason.BAD_CRC
    assert reason(encode_raw(0x1B, 3, b"")[:-1]) == (NakCode.UNKNOWN_TYPE, 3)
    assert reason(encode_raw(0x15, 4, b"")[:-1]) == (NakCode.BAD_LENGTH, 4)
    # HELLO is 12 bytes towards the host and empty towards the device.
    hello = encode_frame(Hello(1, 0, 1, 10, 2000, 500, 4, 1, 10000), 0)[:-1]
    assert reason(hello, Direction.TO_DEVICE) == (NakCode.BAD_LENGTH, 0)
    assert decode_frame(hello, Direction.TO_HOST).message.max_on_ms == 10000  # type: ignore[attr-defined]


def test_errors_are_value_errors_with_one_line_messages() -> None:
    err = MessageError(NakCode.BAD_LENGTH, 7, "STOP takes 1 bytes, got 0")
    assert isinstance(err, ValueError) and "\n" not in str(err)
    assert str(err) == "frame refused: bad_length (seq 7): STOP takes 1 bytes, got 0"


@pytest.mark.parametrize(
    "build",
    [
        lambda: Play(70000, (MotorIntensity(0, 1),)),
        lambda: Play(10, ()),
        lambda: Play(10, tuple(MotorIntensity(0, 1) for _ in range(13))),
        lambda: MotorIntensity(0, 256),
        lambda: MotorIntensity(-1, 0),
        lambda: Ping(b"12345"),
        lambda: Stop(256),
        lambda: Ack(1, True),
        lambda: encode_frame(Ping(), 256),
    ],
)
def test_unsendable_messages_are_refused_on_construction(build: object) -> None:
    with pytest.raises(ProtocolError):
        build()  # type: ignore[operator]


def test_decoder_bounds_buffer_and_reports_overflow_once() -> None:
    decoder = FrameDecoder(Direction.TO_DEVICE)
    assert decoder.feed(bytes([7] * MAX_ENCODED)) == []
    assert decoder.pending == MAX_ENCODED
    assert decoder.feed(b"\x07") == [FrameError(DropReason.TOO_LONG)]
    assert decoder.pending == 0
    assert decoder.feed(bytes([7] * 500)) == []  # still discarding, nothing buffered
    assert decoder.pending == 0
    ping = encode_frame(Ping(b"ok"), 5)
    [frame] = decoder.feed(b"\x00" + ping)
    assert not isinstance(frame, FrameError)
    assert (frame.seq, frame.message) == (5, Ping(b"ok"))


def test_largest_frame_is_accepted_by_the_decoder() -> None:
    # 32 decoded bytes = 33 encoded: the framing takes it; PLAY then refuses 13 pairs by length.
    wire = encode_raw(0x14, 1, b"\x10\x00" + bytes([1, 1] * 13))
    assert len(wire) == MAX_ENCODED + 1
    assert FrameDecoder(Direction.TO_DEVICE).feed(wire) == [
        FrameError(NakCode.BAD_LENGTH, 1, cobs_decode(wire[:-1]))
    ]


def test_decoder_reset_forgets_half_frame() -> None:
    decoder = FrameDecoder(Direction.TO_DEVICE)
    wire = encode_frame(Ping(), 1)
    decoder.feed(b"\x05\x11")
    decoder.reset()
    assert [type(x).__name__ for x in decoder.feed(wire)] == ["DecodedFrame"]
