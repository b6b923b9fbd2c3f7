"""The web layer: aiohttp serves the page and its assets from this package (nothing from a CDN) and a
WebSocket per tab. Every tab gets the same snapshot at the display rate; commands from a tab run in a
worker thread so the event loop never waits on the device. The page itself holds nothing; the state and
the socket are served only to the page's own origin with the run's token (access.py), and each command
is validated before it runs: a bad one gets a reply and one log line, and the socket stays open."""

from __future__ import annotations

import asyncio
import json
import logging
from importlib import resources
from pathlib import Path

from aiohttp import WSMsgType, web

from .access import Access, CommandError, validate_command
from .hand_view import HandView
from .monitor import Monitor

__all__ = ["make_app", "DISPLAY_HZ"]

DISPLAY_HZ = 30.0  # what the page redraws at; the device may stream at 1 kHz
STATIC = Path(str(resources.files("telefmg_view") / "static"))
CONTENT_TYPES = {".js": "text/javascript", ".css": "text/css", ".json": "application/json"}
log = logging.getLogger("telefmg.view")


def make_app(monitor: Monitor, access: Access, data_dir: Path, hand: str, hand_view: HandView) -> web.Application:
    app = web.Application()
    app["monitor"], app["hand"], app["sockets"], app["seeded"] = monitor, hand, set(), set()
    rate_max = min(monitor.band.info.rate_max, monitor.band.info.rate_link_max)
    # the only files served: the page's own and its libraries (static/vendor, from npm)
    assets = {p.relative_to(STATIC).as_posix(): p for p in STATIC.rglob("*") if p.suffix in CONTENT_TYPES}

    def state_of(snapshot: dict) -> dict:
        return {**snapshot, "hand": hand, "hand_pose": hand_view.pose(snapshot["angles"])}

    def check(request: web.Request) -> None:
        why = access.refusal(request.host, request.headers.get("Origin"), request.query.get("token"))
        if why is not None:
            log.warning("telefmg view: refused %s from %s: %s", request.path, request.remote, why)
            raise web.HTTPForbidden(text=why)

    async def run(text: str) -> tuple[dict, str | None]:
        try:
            cmd = validate_command(json.loads(text), rate_max, data_dir)
        except (ValueError, CommandError) as e:  # JSONDecodeError is a ValueError
            why = str(e) if isinstance(e, CommandError) else f"not JSON: {e}"
            log.warning("telefmg view: command refused: %s", why)
            return {"ok": False, "error": why}, None
        reply = await asyncio.get_running_loop().run_in_executor(None, monitor.command, cmd)
        return reply, cmd["action"]

    async def index(_: web.Request) -> web.Response:
        return web.Response(text=(STATIC / "index.html").read_text(), content_type="text/html")

    async def asset(request: web.Request) -> web.Response:
        path = assets.get(request.match_info["path"])
        if path is None:
            raise web.HTTPNotFound()
        return web.Response(body=path.read_bytes(), content_type=CONTENT_TYPES[path.suffix], charset="utf-8")

    async def hand_scene(request: web.Request) -> web.Response:
        check(request)
        return web.json_response(hand_view.scene.scene)

    async def hand_mesh(request: web.Request) -> web.FileResponse:
        check(request)
        path = hand_view.scene.meshes.get(request.match_info["name"])
        if path is None:
            raise web.HTTPNotFound(text="not a mesh of this hand")
        return web.FileResponse(path, headers={"Content-Type": "model/stl"})

    async def recording(request: web.Request) -> web.FileResponse:
        """A recording this run made, downloaded: only those in the page's list, from the data folder."""
        check(request)
        name = request.match_info["name"]
        made = {r["name"]: Path(r["path"]) for r in monitor.recordings}
        if name not in made or made[name].parent != data_dir or not made[name].is_file():
            raise web.HTTPNotFound(text="not a recording of this run")
        disposition = f'attachment; filename="{name}"'
        return web.FileResponse(made[name], headers={"Content-Disposition": disposition})

    async def state(request: web.Request) -> web.Response:
        check(request)
        return web.json_response(state_of(monitor.snapshot()))

    async def socket(request: web.Request) -> web.WebSocketResponse:
        check(request)  # before the upgrade: a refused caller gets a 403 and no state
        ws = web.WebSocketResponse(heartbeat=10, max_msg_size=64 * 1024)
        await ws.prepare(request)
        app["sockets"].add(ws)
        try:
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    reply, action = await run(msg.data)
                    await ws.send_json({"reply": reply, "action": action})
                elif msg.type == WSMsgType.BINARY:
                    await ws.send_json({"reply": {"ok": False, "error": "commands are JSON text"}, "action": None})
        finally:
            app["sockets"].discard(ws)
            app["seeded"].discard(ws)
        return ws

    async def broadcast(app_: web.Application) -> None:
        # the newest strip and link-history points every open tab has; a new tab first gets them all
        strip_sent = link_sent = -1
        loop, tick = asyncio.get_running_loop(), 1.0 / DISPLAY_HZ
        due = loop.time()
        while True:
            # on a fixed schedule (not a sleep after the work): the page gets its 30 updates a second
            due = max(due + tick, loop.time())
            await asyncio.sleep(due - loop.time())
            monitor.tick()
            fresh = [ws for ws in app_["sockets"] if ws not in app_["seeded"]]
            for ws in fresh:
                await ws.send_str(json.dumps({"state": state_of(monitor.snapshot())}))
                app_["seeded"].add(ws)
            if app_["sockets"]:
                state = state_of(monitor.snapshot(strip_after=strip_sent, link_after=link_sent))
                strip_sent, link_sent = state["strip"]["last"], state["link_history"]["last"]
                text = json.dumps({"state": state})
                for ws in list(app_["sockets"]):
                    if not ws.closed:
                        await ws.send_str(text)

    async def start_broadcast(app_: web.Application) -> None:
        app_["broadcast"] = asyncio.create_task(broadcast(app_))

    async def stop_broadcast(app_: web.Application) -> None:
        app_["broadcast"].cancel()
        for ws in list(app_["sockets"]):
            await ws.close()

    app.router.add_get("/", index)
    app.router.add_get("/static/{path:.+}", asset)
    app.router.add_get("/api/state", state)
    app.router.add_get("/api/hand", hand_scene)
    app.router.add_get("/hand/{name}", hand_mesh)
    app.router.add_get("/recordings/{name}", recording)
    app.router.add_get("/ws", socket)
    app.on_startup.append(start_broadcast)
    app.on_shutdown.append(stop_broadcast)
    return app
