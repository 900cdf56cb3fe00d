"""The content of the vector files: which frames, which breakages, which device sessions.

Kept apart from the JSON plumbing in `__init__` so the list of cases reads as a list. Broken
frames are made with `encode_raw` (any header, any payload, a correct CRC) and then damaged on
purpose; each case says in `why` what it checks. The device sessions live in `sessions`.
"""

from __future__ import annotations

from typing import Any

from ..cobs import cobs_decode, cobs_encode
from ..codec import MAX_ENCODED, encode_frame, encode_raw
from ..crc import CRC_CHECK, CRC_SEED, crc16_mcrf4xx, frame_crc
from ..errors import NakCode
from ..messages import (
    Ack,
    AckStatus,
    Direction,
    Hello,
    HelloRequest,
    Message,
    MotorIntensity,
    Nak,
    Ping,
    Play,
    Pong,
    ResetCause,
    Status,
    StatusRequest,
    Stop,
)
from . import decode_all, message_to_json
from .sessions import build_device

__all__ = ["build_broken", "build_device", "build_frames"]

TO_DEVICE = Direction.TO_DEVICE
TO_HOST = Direction.TO_HOST


def _pairs(*pairs: tuple[int, int]) -> tuple[MotorIntensity, ...]:
    return tuple(MotorIntensity(m, i) for m, i in pairs)


def _golden() -> list[tuple[str, Message, int]]:
    return [
        ("hello_request", HelloRequest(), 0),
        ("ping_empty", Ping(), 1),
        ("ping_token_with_zeros", Ping(b"\x00\x01\x00\xff"), 2),
        ("play_one_motor", Play(300, _pairs((2, 180))), 3),
        ("play_lease_256_motor_0", Play(256, _pairs((0, 255))), 4),
        ("play_twelve_pairs", Play(1000, _pairs(*[(m, 20 * m) for m in range(12)])), 5),
        ("play_max_lease_field", Play(0xFFFF, _pairs((9, 1))), 0xFF),
        ("stop_one", Stop(3), 6),
        ("stop_all", Stop(0xFF), 7),
        ("status_request", StatusRequest(), 8),
        ("hello_boot", Hello(1, 0, 1, 10, 2000, 500, 4, int(ResetCause.EXTERNAL), 10000), 0),
        ("hello_power_on_brown_out",
         Hello(2, 17, 1, 16, 65535, 100, 16, int(ResetCause.POWER_ON | ResetCause.BROWN_OUT),
               65535), 0x2A),
        ("pong_empty", Pong(), 1),
        ("pong_token", Pong(b"\x00\x01\x00\xff"), 2),
        ("ack_executed", Ack(3, AckStatus.EXECUTED), 3),
        ("ack_duplicate", Ack(3, AckStatus.DUPLICATE), 3),
        ("ack_clamped", Ack(0, AckStatus.CLAMPED), 0),
        *[(f"nak_{code.label}", Nak(0x80 + code, code), 0x80 + code)
          for code in NakCode],
        ("status", Status(123456789, 0b1000000101, 65535, 3, 200), 9),
        ("status_zero", Status(0, 0, 0, 0, 0), 0),
    ]


def build_frames() -> dict[str, Any]:
    frames = []
    for name, message, seq in _golden():
        wire = encode_frame(message, seq)
        frame = cobs_decode(wire[:-1])
        frames.append({
            "name": name,
            "direction": message.DIRECTION.value,
            "message": type(message).__name__,
            "type": int(message.TYPE),
            "seq": seq,
            "fields": message_to_json(message),
            "payload": bytes(message).hex(),
            "frame": frame.hex(),
            "crc": f"{frame_crc(frame[:-2]):04x}",
            "wire": wire.hex(),
        })
    return {
        "about": "Golden frames: 'frame' is ver_type|seq|payload|crc with the crc sent "
                 "little-endian; 'crc' is its value as a 16-bit hex number; 'wire' is "
                 "COBS(frame) + 00. Decoding 'wire' in 'direction' gives exactly "
                 "'seq', 'message' and 'fields'; encoding them gives exactly 'wire'.",
        "crc": {"algorithm": "CRC-16/MCRF4XX", "poly_reflected": "8408", "init": "ffff",
                "seed_byte": f"{CRC_SEED:02x}", "check_123456789": f"{CRC_CHECK:04x}"},
        "frames": frames,
    }


def _with_crc(body: bytes, crc: int) -> bytes:
    return cobs_encode(body + bytes((crc & 0xFF, crc >> 8))) + b"\x00"


def _broken_cases() -> list[tuple[str, Direction, bytes, str]]:
    ping = encode_frame(Ping(), 0x11)
    play = encode_frame(Play(300, _pairs((1, 100))), 0x12)
    play_frame = cobs_decode(play[:-1])
    body = play_frame[:-2]
    crc = frame_crc(body)
    flipped_payload = bytearray(play_frame)
    flipped_payload[3] ^= 0x01
    good_crc_33 = encode_raw(0x12, 0x33, bytes(range(1, 30)))  # 33-byte frame, 34 encoded
    return [
        ("bad_crc_low_byte", TO_DEVICE, _with_crc(body, crc ^ 0x0001),
         "CRC low byte off by one bit"),
        ("bad_crc_payload_bit", TO_DEVICE, cobs_encode(bytes(flipped_payload)) + b"\x00",
         "one payload bit flipped after the CRC was computed"),
        ("bad_crc_without_seed", TO_DEVICE, _with_crc(body, crc16_mcrf4xx(body)),
         "CRC computed without the 0xA7 seed byte (e.g. a MAVLink-style frame)"),
        ("bad_crc_big_endian", TO_DEVICE, _with_crc(body, ((crc & 0xFF) << 8) | (crc >> 8)),
         "CRC sent big-endian"),
        ("bad_cobs_code_overruns", TO_DEVICE, bytes.fromhex("0511223300"),
         "code byte 05 promises 4 data bytes, 3 follow"),
        ("bad_cobs_code_ff_short", TO_DEVICE, bytes.fromhex("0211ff") + b"\x00",
         "code byte ff promises 254 bytes"),
        ("bad_cobs_truncated_play", TO_DEVICE, play[:-2] + b"\x00",
         "a PLAY whose last byte was lost: its final COBS block runs past the end"),
        ("too_short_empty_frame", TO_DEVICE, bytes.fromhex("0100"), "COBS of zero bytes"),
        ("too_short_three_bytes", TO_DEVICE, cobs_encode(bytes.fromhex("120000")) + b"\x00",
         "3 decoded bytes, less than ver_type+seq+crc"),
        ("too_long_34_encoded", TO_DEVICE, bytes(range(1, 35)) + b"\x00",
         "34 non-zero bytes before the delimiter: dropped when byte 34 arrives"),
        ("too_long_valid_crc", TO_DEVICE, good_crc_33,
         "a 33-byte frame with a good CRC is still too long (34 encoded bytes)"),
        ("too_long_then_resync", TO_DEVICE, bytes([0x42] * 100) + b"\x00" + ping,
         "100 bytes without a delimiter, then a good PING: dropped once, then resync"),
        ("bad_version_2", TO_DEVICE, encode_raw(0x22, 0x21, b""), "version nibble 2, good CRC"),
        ("bad_version_0", TO_DEVICE, encode_raw(0x02, 0x22, b""), "version nibble 0, good CRC"),
        ("bad_version_before_length", TO_DEVICE, encode_raw(0x24, 0x23, b""),
         "version 2 PLAY without payload: the version is checked before the length"),
        ("bad_crc_before_version", TO_DEVICE, _with_crc(bytes((0x22, 0x24)), 0x1234),
         "version 2 with a wrong CRC: the CRC is checked first, so it is a silent drop"),
        ("unknown_type_0", TO_DEVICE, encode_raw(0x10, 0x31, b""), "type 0x0 does not exist"),
        ("unknown_type_a", TO_DEVICE, encode_raw(0x1A, 0x32, b""), "type 0xA does not exist"),
        ("unknown_type_f", TO_DEVICE, encode_raw(0x1F, 0x33, b"\x01\x02"), "type 0xF"),
        ("unknown_type_ack_to_device", TO_DEVICE, encode_frame(Ack(1, 0), 0x34),
         "ACK is device -> host only (e.g. the host's own output looped back)"),
        ("unknown_type_ping_to_host", TO_HOST, encode_frame(Ping(), 0x35),
         "PING is host -> device only"),
        ("bad_length_hello_request", TO_DEVICE, encode_raw(0x11, 0x41, b"\x00"),
         "HELLO request takes no payload"),
        ("bad_length_ping_token_5", TO_DEVICE, encode_raw(0x12, 0x42, b"\x01\x02\x03\x04\x05"),
         "PING token of 5 bytes"),
        ("bad_length_play_no_pairs", TO_DEVICE, encode_raw(0x14, 0x43, b"\x2c\x01"),
         "PLAY with a lease and no pair"),
        ("bad_length_play_odd", TO_DEVICE, encode_raw(0x14, 0x44, b"\x2c\x01\x01\x64\x02"),
         "PLAY with half a pair"),
        ("bad_length_play_13_pairs", TO_DEVICE,
         encode_raw(0x14, 0x45, b"\x2c\x01" + bytes([1, 1] * 13)),
         "PLAY with 13 pairs: a 32-byte frame (the maximum size) but one pair too many"),
        ("bad_length_stop_empty", TO_DEVICE, encode_raw(0x15, 0x46, b""), "STOP without motor"),
        ("bad_length_stop_two", TO_DEVICE, encode_raw(0x15, 0x47, b"\x01\x02"), "STOP of 2 bytes"),
        ("bad_length_status_request", TO_DEVICE, encode_raw(0x18, 0x48, b"\x00"),
         "STATUS request takes no payload"),
        ("bad_length_hello_10_bytes_to_host", TO_HOST, encode_raw(0x11, 0x00, bytes(10)),
         "HELLO is 12 bytes in protocol 1 (the draft's 10-byte HELLO has no max_on_ms)"),
        ("bad_length_ack_to_host", TO_HOST, encode_raw(0x16, 0x49, b"\x01"), "ACK of 1 byte"),
        ("bad_length_status_to_host", TO_HOST, encode_raw(0x19, 0x4A, bytes(10)),
         "STATUS of 10 bytes"),
        ("resync_after_garbage", TO_DEVICE, bytes.fromhex("13 37 42") + b"\x00" + ping,
         "garbage then 00 (bad COBS), then a good frame"),
        ("flush_zeros_ignored", TO_DEVICE, b"\x00\x00" + ping + b"\x00",
         "empty segments (flush bytes) give nothing at all"),
        ("half_frame_merges", TO_DEVICE, play[:4] + ping,
         "a half frame with no delimiter runs into the next frame: both are lost"),
        ("two_frames_one_read", TO_DEVICE, ping + play, "back to back: two frames"),
    ]


def build_broken() -> dict[str, Any]:
    cases = [
        {"name": name, "direction": direction.value, "why": why, "wire": wire.hex(),
         "expect": decode_all(direction, wire)}
        for name, direction, wire, why in _broken_cases()
    ]
    return {
        "about": "Feed 'wire' to a fresh decoder for 'direction'; it must give exactly "
                 "'expect', in order: {'drop': reason} = drop silently, {'nak': name, 'code', "
                 "'seq'} = a device answers NAK(seq, code), {'frame': ...} = a good frame. "
                 "Device-dependent refusals (bad_motor, too_many_active, on_time_limit) are in "
                 "device.json.",
        "max_encoded_bytes": MAX_ENCODED,
        "cases": cases,
    }

