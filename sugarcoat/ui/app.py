"""The dashboard's web app: a JSON API under ``/api/``, a WebSocket, the page.

=========================================================== ===================================
``GET  /api/systems``                                       names, hosts, mode, components
``GET  /api/state``                                         ``{system: {host: state}}``
``GET  /api/systems/{s}``                                   the file's graph, components
                                                            (config fields, actions), topics
``GET  /api/systems/{s}/events?last=N``                     recent firings (oldest first)
``GET  /api/systems/{s}/topics``                            the topics' latest values
``GET  /api/systems/{s}/topics/image?name=/t``              the latest picture of a topic
``GET  /api/systems/{s}/params``                            the components' live parameters
``GET  /api/systems/{s}/logs?component=c&last=N``           recent log lines (oldest first)
``POST /api/systems/{s}/components/{c}/{start|stop|restart}`` lifecycle commands
``POST /api/systems/{s}/components/{c}/actions/{a}``        ``{"args": {...}}``: the result
``PUT  /api/systems/{s}/components/{c}/config/{field}``     ``{"value": ...}``
``POST /api/systems/{s}/events/{e}/trigger``                run an event's actions
``WS   /api/ws``                                            pushed updates (see Hub)
=========================================================== ===================================

Commands need the token when one is set (``Authorization: Bearer T``, or ``X-Sugar-Token``);
without it the API is read-only. Request bodies are at most :data:`MAX_BODY` bytes.
"""

from __future__ import annotations

import asyncio
import hmac
import json
from importlib import resources
from typing import Any

from fastapi import Body, Depends, FastAPI, HTTPException, Query, Request, WebSocket
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field
from starlette.websockets import WebSocketDisconnect

from sugarcoat.control.names import HISTORY, MAX_PAYLOAD, ros_token
from sugarcoat.errors import ControlError, NoSuchSystemError
from sugarcoat.limits import MAX_LOG_LINES

__all__ = ["create_app", "MAX_BODY"]

#: bytes of a request body, at most
MAX_BODY = MAX_PAYLOAD
#: updates queued per WebSocket before the oldest are dropped
_QUEUE = 500


class ActionArgs(BaseModel):
    """The keyword arguments of a component action."""

    args: dict[str, Any] = Field(default_factory=dict)


class ConfigValue(BaseModel):
    """The new value of a config field (any JSON value)."""

    value: Any = None


class CommandReply(BaseModel):
    """A command's answer: ``ok`` and the result (``call``) or why it was refused."""

    ok: bool
    result: Any = None
    error: str = ""


def _static() -> Any:
    return resources.files("sugarcoat.ui") / "static"


def create_app(hub: Any, token: str | None = None) -> FastAPI:
    """The app serving ``hub`` (a :class:`~sugarcoat.ui.hub.Hub`).

    Args:
        hub: where state, firings, topics and commands come from.
        token: when set, every command request must carry it.
    """
    app = FastAPI(title="Sugarcoat dashboard", version="1",
                  description="The state, firings and topics of running Sugarcoat systems, "
                              "and commands on them (over the control plane).")

    @app.middleware("http")
    async def bounded(request: Request, call_next: Any) -> Any:
        size = request.headers.get("content-length")
        if size is not None and (not size.isdigit() or int(size) > MAX_BODY):
            return JSONResponse({"detail": f"request body larger than {MAX_BODY} bytes"},
                                status_code=413)
        if size is None and "transfer-encoding" in request.headers:
            return JSONResponse({"detail": "a Content-Length is required (no chunked bodies)"},
                                status_code=411)
        return await call_next(request)

    def authorize(request: Request) -> None:
        if token is None:
            return
        given = request.headers.get("x-sugar-token") or ""
        auth = request.headers.get("authorization") or ""
        if auth.lower().startswith("bearer "):
            given = auth[7:].strip()
        if not given or not hmac.compare_digest(given.encode(), token.encode()):
            raise HTTPException(403, "this dashboard is read-only without its token")

    def system_of(system: str) -> str:
        if ros_token(system) != system or not hub.known(system):
            raise HTTPException(404, f"no system {system!r} served here "
                                     f"(served: {', '.join(hub.systems()) or 'none'})")
        return system

    async def command(system: str, verb: str, target: str, args: Any = None) -> CommandReply:
        try:
            result = await run_in_threadpool(hub.command, system, verb, target, args)
        except NoSuchSystemError as exc:
            raise HTTPException(404, exc.message) from None
        except ControlError as exc:
            return CommandReply(ok=False, error=exc.message)
        return CommandReply(ok=True, result=result)

    # --- reads --------------------------------------------------------------------------
    @app.get("/api/systems", tags=["read"], summary="The systems served")
    def systems() -> list[dict[str, Any]]:
        out = []
        for name, hosts in hub.state().items():
            comps = [c for st in hosts.values() for c in st["components"]]
            out.append({"system": name, "hosts": sorted(hosts),
                        "mode": next(iter(hosts.values()))["mode"],
                        "file": hub.file_of(name), "components": len(comps),
                        "components_up": sum(c["lifecycle_state"] == "active" for c in comps)})
        return out

    @app.get("/api/state", tags=["read"],
             summary="The state of every system served: {system: {host: state}}")
    def state() -> dict[str, dict[str, Any]]:
        return hub.state()

    @app.get("/api/systems/{system}", tags=["read"],
             summary="A system's graph (dot, mermaid, svg), components and topics")
    def system_info(system: str) -> dict[str, Any]:
        from sugarcoat.ui.model import describe_system

        system_of(system)
        return describe_system(hub.file_of(system))

    @app.get("/api/systems/{system}/events", tags=["read"], summary="Recent firings")
    def events(system: str, last: int = Query(50, ge=0, le=HISTORY)) -> list[dict[str, Any]]:
        return hub.firings(system_of(system), last)

    @app.get("/api/systems/{system}/topics", tags=["read"],
             summary="The latest value of each topic (sampled at a bounded rate)")
    def topics(system: str) -> list[dict[str, Any]]:
        return hub.sampler.views(system_of(system))

    @app.get("/api/systems/{system}/topics/image", tags=["read"],
             summary="The latest picture of an Image/CompressedImage/OccupancyGrid topic",
             response_class=Response)
    def topic_image(system: str, name: str = Query(..., max_length=256)) -> Response:
        got = hub.sampler.image(system_of(system), name)
        if got is None:
            raise HTTPException(404, f"no picture on {name!r} yet")
        return Response(got[1], media_type=got[0], headers={"Cache-Control": "no-store"})

    @app.get("/api/systems/{system}/params", tags=["read"],
             summary="The live ROS parameters of each component's config fields")
    def params(system: str) -> dict[str, dict[str, Any]]:
        return hub.params.views(system_of(system))

    @app.get("/api/systems/{system}/logs", tags=["read"],
             summary="The recent /rosout lines of the components (oldest first)")
    def logs(system: str, component: str | None = Query(None, max_length=256),
             last: int = Query(0, ge=0, le=MAX_LOG_LINES)) -> list[dict[str, Any]]:
        return hub.logs.lines_of(system_of(system), component, last)

    # --- commands -----------------------------------------------------------------------
    @app.post("/api/systems/{system}/components/{component}/{verb}", tags=["command"],
              summary="start, stop or restart a component", dependencies=[Depends(authorize)])
    async def lifecycle(system: str, component: str, verb: str) -> CommandReply:
        if verb not in ("start", "stop", "restart"):
            raise HTTPException(404, f"no command {verb!r} (start, stop, restart)")
        return await command(system_of(system), verb, component)

    @app.post("/api/systems/{system}/components/{component}/actions/{action}",
              tags=["command"], summary="Run a component action with keyword arguments",
              dependencies=[Depends(authorize)])
    async def call(system: str, component: str, action: str,
                   body: ActionArgs = Body(default_factory=ActionArgs)) -> CommandReply:
        return await command(system_of(system), "call", f"{component}.{action}", body.args)

    @app.put("/api/systems/{system}/components/{component}/config/{field}",
             tags=["command"], summary="Set a config field (the component validates it)",
             dependencies=[Depends(authorize)])
    async def set_field(system: str, component: str, field: str,
                        body: ConfigValue) -> CommandReply:
        return await command(system_of(system), "set", f"{component}.{field}", body.value)

    @app.post("/api/systems/{system}/events/{event}/trigger", tags=["command"],
              summary="Run an event's actions now", dependencies=[Depends(authorize)])
    async def trigger(system: str, event: str) -> CommandReply:
        return await command(system_of(system), "trigger", event)

    @app.get("/api/auth", tags=["read"], summary="Whether commands need a token")
    def auth(request: Request) -> dict[str, bool]:
        try:
            authorize(request)
            allowed = True
        except HTTPException:
            allowed = False
        return {"token_required": token is not None, "commands_allowed": allowed}

    # --- live ---------------------------------------------------------------------------
    @app.websocket("/api/ws")
    async def ws(socket: WebSocket) -> None:
        await socket.accept()
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue(_QUEUE)

        def put(update: dict[str, Any]) -> None:
            if queue.full():
                queue.get_nowait()
            queue.put_nowait(update)

        undo = hub.listen(lambda u: loop.call_soon_threadsafe(put, u))
        try:
            await socket.send_text(json.dumps({
                "type": "hello", "state": hub.state(), "log_lines": hub.logs.lines,
                "firings": {s: hub.firings(s, 50) for s in hub.systems()}}, default=str))
            while True:
                update = await queue.get()
                await socket.send_text(json.dumps(update, default=str))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            undo()

    # --- the page -----------------------------------------------------------------------
    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def index() -> HTMLResponse:
        return HTMLResponse((_static() / "index.html").read_text(encoding="utf-8"))

    app.mount("/static", StaticFiles(directory=str(_static())), name="static")
    return app
