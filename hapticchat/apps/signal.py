"""`hapticchat signal`: run the signaling server; `hapticchat signal token ROOM`: make a token.

The server listens on the host and port of `call.signal_url` unless `--host`/`--port` say
otherwise, admits peers with a room token signed by the secret in `call.signal_secret_file`
(created on first use), or anyone with `--open`. It serves `/ws`, `/health` and the browser-peer
page at `/`.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
import time
from pathlib import Path
from urllib.parse import urlparse

from aiohttp import web

from hapticchat.call.server import ServerOptions, make_app
from hapticchat.call.tokens import load_or_create_secret, make_token
from hapticchat.errors import SignalingError
from hapticchat.settings import CallSettings

__all__ = ["default_bind", "make_room_token", "serve", "start_server"]

def default_bind(settings: CallSettings) -> tuple[str, int]:
    """Host and port taken from `call.signal_url`."""
    url = urlparse(settings.signal_url)
    return url.hostname or "127.0.0.1", url.port or 8765


def _secret_path(settings: CallSettings, secret_file: Path | None) -> Path:
    return (secret_file or Path(settings.signal_secret_file)).expanduser()


def make_room_token(settings: CallSettings, room: str, *, secret_file: Path | None = None,
                    ttl_s: int | None = None) -> str:
    secret = load_or_create_secret(_secret_path(settings, secret_file))
    return make_token(secret, room, ttl_s=ttl_s or settings.token_ttl_s, now_s=time.time())


async def start_server(settings: CallSettings, *, host: str, port: int,
                       secret: bytes | None) -> web.AppRunner:
    """Start the server (`secret=None`: open mode); the caller cleans up the returned runner."""
    options = ServerOptions(secret=secret, heartbeat_s=settings.signal_heartbeat_s,
                            idle_timeout_s=settings.signal_idle_timeout_s)
    runner = web.AppRunner(make_app(options), access_log=None)
    await runner.setup()
    try:
        await web.TCPSite(runner, host, port).start()
    except OSError as exc:
        await runner.cleanup()
        raise SignalingError(f"cannot listen on {host}:{port} ({exc.strerror}); pick another "
                             "--port or stop the program using it") from exc
    return runner


def serve(settings: CallSettings, *, host: str | None, port: int | None, open_mode: bool,
          secret_file: Path | None = None) -> int:
    bind_host, bind_port = default_bind(settings)
    host = host or bind_host
    port = bind_port if port is None else port

    secret = None if open_mode else load_or_create_secret(_secret_path(settings, secret_file))

    async def main() -> None:
        runner = await start_server(settings, host=host, port=port, secret=secret)
        actual = runner.addresses[0][1] if runner.addresses else port
        mode = "open (no token needed)" if open_mode else "room tokens required"
        print(f"signaling on ws://{host}:{actual}/ws, {mode}; health at "
              f"http://{host}:{actual}/health", file=sys.stderr, flush=True)
        try:
            await asyncio.Event().wait()
        finally:
            await runner.cleanup()

    with contextlib.suppress(KeyboardInterrupt):
        asyncio.run(main())
    return 0
