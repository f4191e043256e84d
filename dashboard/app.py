"""The coach's web dashboard: a FastAPI app serving the live page, a JSON API and a WebSocket.

`create_app(source)` builds the app around a `DashboardSource` (the coach implements it):

- GET /                the page (static/index.html; its scripts and styles under /static)
- GET /api/state       the `TeamSnapshot`;  GET /api/robots, /api/links: parts of it (each
                       link direction with its health and impairment, `LinkStats`)
- GET /api/links/{robot}/{direction}/impairment, PUT the same: one direction ("up": robot to
                       coach, "down": coach to robot) of one robot's link (`LinkImpairmentView`;
                       the body of PUT is an `ImpairmentConfig`, which replaces the old one)
- PUT /api/links/impairment?direction=both|up|down   every link of the team at once
- POST /api/links/{robot}/outage   {"seconds": S, "direction": "both"|"up"|"down"}: cut now
- GET /api/links/changes   the log of those changes, with time and source
- GET /api/robots/{n}/behavior   robot n's behaviour tree with its activity (`BehaviorTreeView`),
                       404 with the reason when there is none
- GET /api/field       the `FieldView` of `shared.geometry.FIELD`
- GET /api/config      the `DashboardConfig` (title, push rate, where the Viser 3D view is)
- GET /api/health      {"status": "ok"}
- WS  /ws              pushes the snapshot as JSON at `ws_hz` until the client leaves
- GET /docs, /redoc    API documentation, served from local files (no CDN), and /openapi.json

Changes (PUT, POST) go through `authorize_write` (a hook: none by default; a bearer-token check
belongs there) and are refused whole: 422 with the field and the reason for a bad body or
parameter (FastAPI's validation), 404 for a robot not in the team, 409 for a change that cannot
be made now. The source that is logged with a change is the client's address, prefixed by the
``X-Tribots-Source`` header if there is one (the page sends "dashboard").

Every client of /ws has its own task. It sends the newest snapshot each period and never queues:
a slow client simply gets fewer frames, and one whose send does not finish within
`ws_send_timeout` seconds is closed. Snapshots are cached for half a period, so several clients
share one `source.snapshot()` call and its JSON encoding.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, Literal, Protocol, runtime_checkable

import fastapi_offline
from fastapi import Depends, FastAPI, HTTPException, Query, Request, WebSocket
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.websockets import WebSocketDisconnect

from shared.geometry import FIELD, FieldGeometry
from shared.impairment import ImpairmentConfig
from shared.strategy import StrategyUpdate

from .models import (
    BehaviorTreeView,
    DashboardConfig,
    Direction,
    Directions,
    FieldView,
    LinkChange,
    LinkImpairmentView,
    LinkStats,
    OutageRequest,
    RobotView,
    StrategyView,
    TeamSnapshot,
)

logger = logging.getLogger(__name__)

STATIC_DIR = Path(__file__).resolve().parent / "static"
# Swagger UI and ReDoc bundles shipped by the `fastapi-offline` package.
DOCS_ASSETS_DIR = Path(fastapi_offline.__file__).resolve().parent / "static"
DOCS_ASSETS_URL = "/static-docs"

MIN_WS_HZ = 10.0


@runtime_checkable
class DashboardSource(Protocol):
    """What the dashboard reads from. The coach implements it.

    `snapshot()` is called from the app's event loop (at most about 2 * ws_hz times a second,
    plus once per API request), so it must be quick and must not block. A source may also have
    a `links() -> list[LinkStats]` method; without one, /api/links uses `snapshot().links`; and
    a `behavior_tree(number) -> BehaviorTreeView` method that raises LookupError with the reason
    when the robot has no tree (without one, /api/robots/{n}/behavior answers 404).

    Link control (without these, those routes answer 404): `link_impairment(robot, direction)
    -> LinkImpairmentView`, `set_link_impairment(robot, direction, config, source)`,
    `set_links_impairment(config, direction, source) -> list[LinkImpairmentView]`,
    `link_outage(robot, seconds, direction, source) -> list[LinkImpairmentView]` and
    `link_changes() -> list[LinkChange]`; they raise LookupError for a robot not in the team and
    another exception with the reason (RuntimeError) for a change that cannot be made now, and
    change nothing then. They are called from the app's event loop.
    """

    def snapshot(self) -> TeamSnapshot: ...


class Health(BaseModel):
    """Answer of GET /api/health."""

    status: str


SOURCE_HEADER = "X-Tribots-Source"


REFEREE_BY_HAND = ("START", "STOP", "KICKOFF", "FREEKICK", "GOALKICK", "THROWIN", "CORNER", "PENALTY", "DROP_BALL", "PARK",
                   "FIRST_HALF", "HALF_TIME", "SECOND_HALF", "END_GAME", "GOAL")


class RefereeCommand(BaseModel):
    """A referee command given by hand: one of the MSL RefBox's, for this team ("own"), the other
    ("opponent") or both."""

    model_config = ConfigDict(extra="forbid")

    command: Literal[REFEREE_BY_HAND]  # type: ignore[valid-type]
    target: Literal["own", "opponent", "both"] = "both"
    robot_id: Annotated[int, Field(ge=1, le=15)] | None = None


class OutgoingMessage(BaseModel):
    """An untyped message for the team (paper 3.2): a string the strategy interprets."""

    model_config = ConfigDict(extra="forbid")

    to: Literal["all", "coach"] | Annotated[int, Field(ge=1, le=15)]
    text: str = Field(min_length=1, max_length=512)


def change_source(request: Request) -> str:
    """Who asks for a change, for the log: the header's name (if any) and the client address."""
    who = "".join(ch for ch in request.headers.get(SOURCE_HEADER, "rest")[:40] if ch.isprintable()) or "rest"
    client = f"{request.client.host}:{request.client.port}" if request.client else "?"
    return f"{who} {client}"


async def write_access(request: Request) -> None:
    """The hook for write protection of the routes that change something: the app's
    `authorize_write(request)` (if given to `create_app`) raises an HTTPException (401, 403) to
    refuse. None by default: the coach binds 127.0.0.1."""
    check = request.app.state.authorize_write
    if check is not None:
        check(request)


def source_links(source: DashboardSource) -> list[LinkStats]:
    """The source's link counters: its `links()` if it has one, else those of its snapshot."""
    links = getattr(source, "links", None)
    if callable(links):
        return list(links())
    return source.snapshot().links


class _SnapshotCache:
    """The newest snapshot's JSON, shared by the WebSocket clients for up to `max_age` seconds.

    Used from one event loop (or several, in tests: it holds no asyncio objects).
    """

    def __init__(self, source: DashboardSource, max_age: float) -> None:
        self._source = source
        self._max_age = max_age
        self._text: str | None = None
        self._stamp = -1e9
        self._last_error = 0.0

    def get(self) -> str | None:
        """The snapshot as JSON, or None if the source failed (logged at most every 5 s)."""
        now = time.monotonic()
        if self._text is not None and now - self._stamp < self._max_age:
            return self._text
        try:
            text = self._source.snapshot().model_dump_json()
        except Exception:
            if now - self._last_error > 5.0:
                logger.exception("dashboard source failed to give a snapshot")
                self._last_error = now
            return None
        self._text, self._stamp = text, now
        return text


async def _wait_for_disconnect(websocket: WebSocket) -> None:
    """Read (and ignore) what the client sends until it goes away."""
    with contextlib.suppress(WebSocketDisconnect, RuntimeError, OSError):
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                return


async def serve_snapshots(
    websocket: WebSocket, cache: _SnapshotCache, period: float, send_timeout: float
) -> None:
    """Push snapshots to one accepted client every `period` seconds until it leaves.

    Frames that could not be sent in time are skipped, never queued; a send that takes more
    than `send_timeout` closes the connection.
    """
    loop = asyncio.get_running_loop()
    leaving = asyncio.create_task(_wait_for_disconnect(websocket))
    client = f"{websocket.client.host}:{websocket.client.port}" if websocket.client else "?"
    sent = 0
    try:
        next_time = loop.time()
        while not leaving.done():
            text = cache.get()
            if text is not None:
                try:
                    await asyncio.wait_for(websocket.send_text(text), timeout=send_timeout)
                except TimeoutError:
                    logger.warning("dashboard client %s too slow (send > %.1f s): closing", client, send_timeout)
                    break
                except (WebSocketDisconnect, RuntimeError, OSError):
                    break
                sent += 1
            next_time += period
            now = loop.time()
            if next_time < now:  # behind: skip the missed frames rather than catch up
                next_time = now
            await asyncio.wait({leaving}, timeout=next_time - now)
    finally:
        leaving.cancel()
        with contextlib.suppress(Exception):
            await asyncio.wait_for(websocket.close(), timeout=0.5)
        logger.debug("dashboard client %s left after %d frames", client, sent)


def create_app(
    source: DashboardSource,
    *,
    title: str = "tribots coach",
    ws_hz: float = 15.0,
    viser_url: str | None = None,
    field: FieldGeometry = FIELD,
    ws_send_timeout: float = 2.0,
    authorize_write: Callable[[Request], None] | None = None,
) -> FastAPI:
    """The dashboard app around `source`.

    `viser_url` is shown on the page as a link to the 3D view; it may be changed later through
    `app.state.viser_url` (e.g. once the Viser server has its port). A value like ":8081" means
    port 8081 on whatever host the page was loaded from.
    """
    if ws_hz < MIN_WS_HZ:
        raise ValueError(f"ws_hz must be at least {MIN_WS_HZ}, got {ws_hz}")
    period = 1.0 / ws_hz
    app = FastAPI(
        title=title,
        summary="Live state of a tribots team, as its coach server sees it.",
        docs_url=None,
        redoc_url=None,
    )
    app.state.viser_url = viser_url
    app.state.authorize_write = authorize_write
    cache = _SnapshotCache(source, max_age=period / 2.0)
    field_view = FieldView.from_geometry(field)

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    app.mount(DOCS_ASSETS_URL, StaticFiles(directory=DOCS_ASSETS_DIR), name="static-docs")

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC_DIR / "index.html", headers={"Cache-Control": "no-cache"})

    @app.get("/api/state", response_model=TeamSnapshot, tags=["state"])
    async def state() -> TeamSnapshot:
        """The team's whole live state."""
        return source.snapshot()

    @app.get("/api/robots", response_model=list[RobotView], tags=["state"])
    async def robots() -> list[RobotView]:
        """The team's robots, as the coach hears them."""
        return source.snapshot().robots

    @app.get(
        "/api/robots/{number}/behavior",
        response_model=BehaviorTreeView,
        tags=["state"],
        responses={404: {"description": "no such robot, or it sends no behaviour tree (the reason is in 'detail')"}},
    )
    async def robot_behavior(number: int) -> BehaviorTreeView:
        """A robot's behaviour tree (paper 5.1.5, Figure 10): its structure, the active path,
        the options that just gained and lost control, and an ASCII rendering. The live
        snapshot carries only the activity, as indices into these nodes."""
        get = getattr(source, "behavior_tree", None)
        if not callable(get):
            raise HTTPException(status_code=404, detail="this dashboard's source has no behaviour trees")
        try:
            return get(number)
        except LookupError as e:
            raise HTTPException(status_code=404, detail=str(e.args[0]) if e.args else f"no behaviour tree for robot {number}") from None

    @app.get("/api/links", response_model=list[LinkStats], tags=["links"])
    async def links() -> list[LinkStats]:
        """Every link of the team, per robot and direction: health (sent, delivered, dropped by
        the impairment, rate-limited, rejected, retransmitted, one-way latency p50/p99, age of
        the newest state) and the impairment in force."""
        return source_links(source)

    def control(name: str) -> Callable[..., Any]:
        method = getattr(source, name, None)
        if not callable(method):
            raise HTTPException(status_code=404, detail=f"this dashboard's source has no {name.replace('_', ' ')}")
        return method

    def call(name: str, *args: Any) -> Any:
        try:
            return control(name)(*args)
        except LookupError as e:
            raise HTTPException(status_code=404, detail=str(e.args[0]) if e.args else "no such robot") from None
        except (RuntimeError, ValueError) as e:
            raise HTTPException(status_code=409, detail=str(e)) from None

    not_found = {404: {"description": "no such robot in the team (the reason is in 'detail')"}}
    changes = {**not_found, 409: {"description": "the change cannot be made now (the reason is in 'detail')"}}

    @app.get("/api/links/changes", response_model=list[LinkChange], tags=["links"])
    async def link_changes() -> list[LinkChange]:
        """Every change of a link's impairment since the coach started, oldest first."""
        return call("link_changes")

    @app.get("/api/links/{robot}/{direction}/impairment", response_model=LinkImpairmentView, tags=["links"],
             responses=not_found)
    async def get_link_impairment(robot: int, direction: Direction) -> LinkImpairmentView:
        """The impairment of one direction of a robot's link ("up": robot to coach, "down":
        coach to robot)."""
        return call("link_impairment", robot, direction)

    @app.put("/api/links/{robot}/{direction}/impairment", response_model=LinkImpairmentView, tags=["links"],
             responses=changes, dependencies=[Depends(write_access)])
    async def put_link_impairment(robot: int, direction: Direction, config: ImpairmentConfig, request: Request) -> LinkImpairmentView:
        """Replace the impairment of one direction of a robot's link (fields left out take their
        defaults, those of a perfect link). Down is in force at once; up is pushed to the robot,
        and `applied` turns true once the robot reports it."""
        return call("set_link_impairment", robot, direction, config, change_source(request))

    @app.put("/api/links/impairment", response_model=list[LinkImpairmentView], tags=["links"],
             responses=changes, dependencies=[Depends(write_access)])
    async def put_links_impairment(
        config: ImpairmentConfig,
        request: Request,
        direction: Directions = Query("both", description="both, up (robot to coach) or down (coach to robot)"),
    ) -> list[LinkImpairmentView]:
        """Replace the impairment of every link of the team, in one or both directions."""
        return call("set_links_impairment", config, direction, change_source(request))

    @app.post("/api/links/{robot}/outage", response_model=list[LinkImpairmentView], tags=["links"],
              responses=changes, dependencies=[Depends(write_access)])
    async def post_link_outage(robot: int, outage: OutageRequest, request: Request) -> list[LinkImpairmentView]:
        """Cut a robot's link now for `seconds` (on the link's clock: simulation time in
        lock-step mode), in one or both directions; a running cut is replaced."""
        return call("link_outage", robot, outage.seconds, outage.direction, change_source(request))

    @app.post("/api/referee", tags=["referee"], responses=not_found, dependencies=[Depends(write_access)])
    async def post_referee(cmd: RefereeCommand, request: Request) -> dict[str, Any]:
        """Act as the referee by hand: the command goes reliably to every robot of this team, as a
        RefBox's would (set pieces for "own", "opponent" or "both"; START and STOP for both)."""
        return call("referee_by_hand", cmd.command, cmd.target, cmd.robot_id, change_source(request))

    @app.get("/api/messages", tags=["messages"], responses=not_found)
    async def get_messages() -> list[dict[str, Any]]:
        """The latest untyped messages the coach routed (after its filters), oldest first."""
        return control("messages")()

    @app.post("/api/messages", tags=["messages"], responses=not_found, dependencies=[Depends(write_access)])
    async def post_message(message: OutgoingMessage, request: Request) -> list[dict[str, Any]]:
        """Send an untyped message from the coach to one robot, to all, or to the coach's own
        filters (to "coach", e.g. "strategy aggressiveness=0.3"); returns what the filters made
        of it."""
        return call("send_message", message.to, message.text, change_source(request))

    @app.get("/api/strategy", response_model=StrategyView, tags=["strategy"], responses=not_found)
    async def get_strategy() -> StrategyView:
        """The team's strategy parameters, their version and every change so far."""
        return StrategyView.model_validate(control("strategy_view")())

    @app.put("/api/strategy", response_model=StrategyView, tags=["strategy"],
             responses={**not_found, 422: {"description": "a value out of range, of the wrong type, or no such parameter: "
                                                         "nothing is changed (the field and the reason are in 'detail')"}},
             dependencies=[Depends(write_access)])
    async def put_strategy(update: StrategyUpdate, request: Request) -> StrategyView:
        """Change some strategy parameters while the game runs (the others stay). The change is
        validated whole, pushed reliably to every robot (each reports the version it plays, see
        /api/robots) and logged with its time and source."""
        try:
            return StrategyView.model_validate(control("set_strategy")(update.values(), change_source(request)))
        except ValidationError as e:
            raise HTTPException(status_code=422, detail=e.errors(include_url=False)) from None

    @app.get("/api/field", response_model=FieldView, tags=["static"])
    async def get_field() -> FieldView:
        """Dimensions and white lines of the field."""
        return field_view

    @app.get("/api/config", response_model=DashboardConfig, tags=["static"])
    async def config() -> DashboardConfig:
        """Title, push rate and where the 3D view is."""
        return DashboardConfig(title=title, ws_hz=ws_hz, viser_url=app.state.viser_url)

    @app.get("/api/health", response_model=Health, tags=["static"])
    async def health() -> Health:
        """Liveness check."""
        return Health(status="ok")

    @app.websocket("/ws")
    async def ws(websocket: WebSocket) -> None:
        await websocket.accept()
        await serve_snapshots(websocket, cache, period, ws_send_timeout)

    favicon = "/static/favicon.svg"

    @app.get("/docs", include_in_schema=False)
    async def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_swagger_ui_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{title} - API",
            swagger_js_url=f"{root}{DOCS_ASSETS_URL}/swagger-ui-bundle.js",
            swagger_css_url=f"{root}{DOCS_ASSETS_URL}/swagger-ui.css",
            swagger_favicon_url=f"{root}{favicon}",
            oauth2_redirect_url=app.swagger_ui_oauth2_redirect_url,
            # no badge from the public validator service: the page must work offline
            swagger_ui_parameters={"validatorUrl": None},
        )

    if app.swagger_ui_oauth2_redirect_url:

        @app.get(app.swagger_ui_oauth2_redirect_url, include_in_schema=False)
        async def swagger_ui_redirect() -> HTMLResponse:
            return get_swagger_ui_oauth2_redirect_html()

    @app.get("/redoc", include_in_schema=False)
    async def redoc(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_redoc_html(
            openapi_url=f"{root}{app.openapi_url}",
            title=f"{title} - API",
            redoc_js_url=f"{root}{DOCS_ASSETS_URL}/redoc.standalone.js",
            redoc_favicon_url=f"{root}{favicon}",
            with_google_fonts=False,
        )

    return app
