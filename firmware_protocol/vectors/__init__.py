"""Golden and broken frames plus device scenarios: the shared test vectors, as JSON.

`python -m firmware_protocol.vectors` regenerates `frames.json` (every message type and direction,
decoded fields and exact bytes), `broken.json` (byte streams and the drop reason or NAK each must
give, in order) and `device.json` (scripted sessions run through the reference `Device`: bytes in
at a time, bytes out, every motor's intensity and lease end after each step). The Python codec,
the emulator and the C firmware are all tested against these files; a test checks that the
committed files equal what this module generates, so a change here shows up in review as a diff.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from ..codec import DecodedFrame, FrameDecoder, FrameError
from ..errors import DropReason
from ..messages import MESSAGE_CLASSES, Direction, Message, MotorIntensity

__all__ = [
    "VECTOR_DIR",
    "VECTOR_FILES",
    "build_all",
    "describe_result",
    "load",
    "message_from_json",
    "message_to_json",
    "write_all",
]

VECTOR_DIR = Path(__file__).resolve().parent
VECTOR_FILES = ("frames.json", "broken.json", "device.json")


def message_to_json(message: Message) -> dict[str, Any]:
    """A message's fields as JSON values (bytes as hex, PLAY pairs as objects)."""
    fields: dict[str, Any] = {}
    for field in dataclasses.fields(message):  # type: ignore[arg-type]
        value = getattr(message, field.name)
        if isinstance(value, bytes):
            value = value.hex()
        elif field.name == "pairs":
            value = [{"motor": p.motor, "intensity": p.intensity} for p in value]
        fields[field.name] = value
    return fields


def message_from_json(direction: str, type_nibble: int, fields: dict[str, Any]) -> Message:
    """The inverse of `message_to_json` for the class at (direction, type)."""
    cls = MESSAGE_CLASSES[(Direction(direction), type_nibble)]
    values: dict[str, Any] = {}
    for name, value in fields.items():
        if name == "token":
            value = bytes.fromhex(value)
        elif name == "pairs":
            value = tuple(MotorIntensity(p["motor"], p["intensity"]) for p in value)
        values[name] = value
    return cls(**values)


def describe_result(item: DecodedFrame | FrameError) -> dict[str, Any]:
    """One decoder result as the vectors state it."""
    if isinstance(item, DecodedFrame):
        message = item.message
        return {"frame": {"seq": item.seq, "message": type(message).__name__,
                          "type": int(message.TYPE), "fields": message_to_json(message)}}
    if isinstance(item.reason, DropReason):
        return {"drop": item.reason.value}
    return {"nak": item.reason.label, "code": int(item.reason), "seq": item.seq}


def decode_all(direction: Direction, wire: bytes) -> list[dict[str, Any]]:
    return [describe_result(item) for item in FrameDecoder(direction).feed(wire)]


def build_all() -> dict[str, Any]:
    """Every vector file's content, keyed by file name."""
    from .build import build_broken, build_device, build_frames

    return {"frames.json": build_frames(), "broken.json": build_broken(),
            "device.json": build_device()}


def dump(content: Any) -> str:
    """JSON, one line per flat object or list (a frame's fields, a motor list), indented."""
    return _dump(content, "") + "\n"


def _dump(value: Any, indent: str) -> str:
    if isinstance(value, dict):
        items = list(value.items())
    elif isinstance(value, list):
        items = [(None, v) for v in value]
    else:
        return json.dumps(value)
    if not any(isinstance(v, dict | list) for _, v in items):
        return json.dumps(value, separators=(", ", ": "))
    inner = indent + " "
    lines = [inner + ("" if k is None else f"{json.dumps(k)}: ") + _dump(v, inner)
             for k, v in items]
    opening, closing = ("{", "}") if isinstance(value, dict) else ("[", "]")
    return opening + "\n" + ",\n".join(lines) + "\n" + indent + closing


def write_all(directory: Path = VECTOR_DIR) -> list[Path]:
    """(Re)write the vector files; return their paths."""
    paths = []
    for name, content in build_all().items():
        path = directory / name
        path.write_text(dump(content), encoding="utf-8")
        paths.append(path)
    return paths


def load(name: str) -> Any:
    """A committed vector file, parsed."""
    return json.loads((VECTOR_DIR / name).read_text(encoding="utf-8"))
