"""CRC-16/MCRF4XX with the protocol's seed byte, as MAVLink's `crc_accumulate` + CRC_EXTRA.

CRC-16/MCRF4XX: polynomial 0x1021 reflected (0x8408), init 0xFFFF, input and output reflected,
no final XOR; the check value of ASCII `123456789` is 0x6F91. A frame's CRC runs over `ver_type`,
`seq` and the payload and then over one more byte, `CRC_SEED` (0xA7), which is never sent: a
frame of another protocol that uses the same CRC (MAVLink, X.25 without its final XOR) fails.
The bitwise loop is what an 8-bit AVR runs too (avr-libc's `_crc_ccitt_update` is the same
function), so the firmware and this module cannot disagree on a table.
"""

from __future__ import annotations

__all__ = ["CRC_CHECK", "CRC_INIT", "CRC_SEED", "crc16_mcrf4xx", "frame_crc"]

#: Initial value of the CRC register.
CRC_INIT = 0xFFFF
#: The protocol seed fed after the frame's bytes (MAVLink's CRC_EXTRA idea).
CRC_SEED = 0xA7
#: CRC-16/MCRF4XX of ASCII "123456789" (no seed): the catalogue's check value.
CRC_CHECK = 0x6F91


def crc16_mcrf4xx(data: bytes, crc: int = CRC_INIT) -> int:
    """Continue a CRC-16/MCRF4XX over `data` from register value `crc`."""
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0x8408 if crc & 1 else crc >> 1
    return crc


def frame_crc(body: bytes) -> int:
    """The CRC a frame carries: over `ver_type`, `seq`, payload, then the seed byte."""
    return crc16_mcrf4xx(bytes((CRC_SEED,)), crc16_mcrf4xx(body))
