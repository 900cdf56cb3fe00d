"""Room tokens, the haptics/1 schema and the wearer's policy (pure parts, no sockets)."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from hapticchat.call.policy import (
    Activate,
    HapticsCaps,
    HapticsPolicy,
    RateLimiter,
    Release,
    StopAll,
)
from hapticchat.call.schema import Hello, MessageError, Stop, Touch, decode, encode
from hapticchat.call.tokens import load_or_create_secret, make_token, verify_token
from hapticchat.errors import SignalingError

SECRET = b"0123456789abcdef0123456789abcdef"


def test_token_admits_its_room_until_expiry() -> None:
    token = make_token(SECRET, "kitchen", ttl_s=60, now_s=1000.0)
    verify_token(SECRET, token, "kitchen", now_s=1059.0)
    with pytest.raises(SignalingError, match="expired"):
        verify_token(SECRET, token, "kitchen", now_s=1061.0)
    with pytest.raises(SignalingError, match="for room 'kitchen'"):
        verify_token(SECRET, token, "garden", now_s=1001.0)


def test_token_with_other_secret_or_tampered_payload_is_refused() -> None:
    token = make_token(SECRET, "r", ttl_s=60, now_s=0.0)
    with pytest.raises(SignalingError, match="signature"):
        verify_token(b"another-secret-of-32-bytes......", token, "r", now_s=1.0)
    forged = make_token(b"x" * 32, "r", ttl_s=10**9, now_s=0.0).split(".")[0]
    with pytest.raises(SignalingError, match="signature"):
        verify_token(SECRET, forged + "." + token.split(".")[1], "r", now_s=1.0)
    with pytest.raises(SignalingError, match="not a room token"):
        verify_token(SECRET, "garbage", "r", now_s=1.0)


def test_secret_file_is_created_private_and_reused(tmp_path: Path) -> None:
    path = tmp_path / "sub" / "secret"
    first = load_or_create_secret(path)
    assert len(first) == 64
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert load_or_create_secret(path) == first


def test_messages_round_trip() -> None:
    touch = Touch(seq=7, phase="move", box=8, fx=0.25, fy=0.75, bx=0.1, by=0.9,
                  intensity=200 / 255, lease_ms=300, t_ms=12.5)
    hello = Hello(jacket=True, layout="vest-10", boxes=(0, 1, 2), max_intensity=1.0,
                  max_lease_ms=1000, consent="granted")
    for message in (touch, hello, Stop(seq=3, reason="mute")):
        assert decode(encode(message)) == message


@pytest.mark.parametrize(("raw", "reason"), [
    ("{not json", "malformed"),
    ("[1, 2]", "malformed"),
    ('{"schema": "haptics/2", "type": "touch"}', "schema"),
    ('{"schema": "haptics/1", "type": "kiss"}', "type"),
    ('{"schema": "haptics/1", "type": "touch", "seq": 1, "phase": "hover", "box": 1, '
     '"fx": 0.1, "fy": 0.1, "intensity": 1, "lease_ms": 1}', "phase"),
    ('{"schema": "haptics/1", "type": "touch", "seq": 1, "phase": "down", "box": 1, '
     '"fx": 1.5, "fy": 0.1, "intensity": 1, "lease_ms": 1}', "fx"),
    ('{"schema": "haptics/1", "type": "touch", "seq": 1, "phase": "down", "box": 1, '
     '"fx": 0.5, "fy": 0.1, "intensity": 300, "lease_ms": 1}', "intensity"),
    ('{"schema": "haptics/1", "type": "touch", "seq": true, "phase": "down", "box": 1, '
     '"fx": 0.5, "fy": 0.1, "intensity": 3, "lease_ms": 1}', "seq"),
    ('{"schema": "haptics/1", "type": "stop", "seq": 1, "pad": "' + "x" * 1100 + '"}', "too large"),
])
def test_invalid_messages_name_the_problem(raw: str, reason: str) -> None:
    with pytest.raises(MessageError, match=reason):
        decode(raw)


def greedy(seq: int, box: int | None, phase: str = "down") -> Touch:
    return Touch(seq=seq, phase=phase, box=box, fx=0.5, fy=0.5, intensity=1.0,  # type: ignore[arg-type]
                 lease_ms=60_000, t_ms=0.0)


def test_policy_clamps_intensity_and_lease_to_the_wearers_caps() -> None:
    policy = HapticsPolicy("always", HapticsCaps(max_intensity=0.4, max_lease_ms=500))
    (action,) = policy.on_message(greedy(1, 3), t_ms=0.0)
    assert isinstance(action, Activate)
    assert action.activation.intensity == pytest.approx(0.4)
    assert action.activation.lease_ms == 500


def test_policy_releases_the_old_box_when_the_finger_moves_on() -> None:
    policy = HapticsPolicy("always", HapticsCaps())
    policy.on_message(greedy(1, 3), t_ms=0.0)
    actions = policy.on_message(greedy(2, 4, "move"), t_ms=10.0)
    assert actions[0] == Release(3)
    assert isinstance(actions[1], Activate) and actions[1].activation.box == 4
    assert policy.on_message(greedy(3, None, "up"), t_ms=20.0) == [Release(4)]
    assert policy.active_box is None


def test_consent_gates_touches_and_mute_stops_at_once() -> None:
    never = HapticsPolicy("never", HapticsCaps())
    assert never.on_message(greedy(1, 3), t_ms=0.0) == []
    never.grant()
    assert never.consent == "denied"
    ask = HapticsPolicy("ask", HapticsCaps())
    assert ask.on_message(greedy(1, 3), t_ms=0.0) == []
    ask.grant()
    assert isinstance(ask.on_message(greedy(2, 3), t_ms=1.0)[0], Activate)
    assert ask.set_muted(True) == [StopAll("muted")]
    assert ask.consent == "muted"
    assert ask.on_message(greedy(3, 3), t_ms=2.0) == []


def test_watchdog_expiry_after_the_renewal_gap() -> None:
    policy = HapticsPolicy("always", HapticsCaps())
    policy.on_message(greedy(1, 3), t_ms=100.0)
    assert not policy.expired(390.0, watchdog_ms=300)
    assert policy.expired(401.0, watchdog_ms=300)


def test_rate_limiter_passes_the_rate_and_drops_a_flood() -> None:
    limiter = RateLimiter(rate_hz=60.0, burst=20)
    # 1,000 messages in one second (one per ms): the burst plus ~60 pass.
    passed = sum(limiter.allow(float(t)) for t in range(1000))
    assert 75 <= passed <= 82
    steady = RateLimiter(rate_hz=60.0, burst=20)
    assert all(steady.allow(t * 1000.0 / 50) for t in range(200))  # 50 Hz is under the rate


def test_encode_is_compact_json_with_wire_intensity() -> None:
    wire = json.loads(encode(Touch(seq=1, phase="down", box=0, fx=0.5, fy=0.5, intensity=0.5)))
    assert wire["intensity"] == 128
    assert wire["schema"] == "haptics/1"
