"""Tests of the dashboard app over HTTP and WebSocket (FastAPI's TestClient, no real sockets),
of the per-client WebSocket pump with stub sockets, and of the Viser view on 127.0.0.1 (no browser)."""

from __future__ import annotations

import asyncio
import contextlib
import re
import time
from collections.abc import Iterator
from typing import Any
from urllib.parse import urlparse

import httpx
import pytest
from fastapi.testclient import TestClient

from dashboard.app import DashboardSource, _SnapshotCache, create_app, serve_snapshots
from dashboard.models import DashboardConfig, FieldView, LinkStats, RobotView, TeamSnapshot
from dashboard.viser_view import ViserView
from shared.geometry import FIELD


@pytest.fixture
def client(fake_source: DashboardSource) -> Iterator[TestClient]:
    with TestClient(create_app(fake_source, viser_url=":8081")) as c:
        yield c


def test_state_validates_and_moves(client: TestClient) -> None:
    a = TeamSnapshot.model_validate(client.get("/api/state").json())
    b = TeamSnapshot.model_validate(client.get("/api/state").json())
    assert a.team == "blue" and len(a.robots) == 5 and a.truth is not None
    assert (a.robots[0].x, a.robots[0].y) != (b.robots[0].x, b.robots[0].y)
    assert a.score == {"blue": 1, "yellow": 0}


def test_robots_links_config_health(client: TestClient) -> None:
    robots = [RobotView.model_validate(r) for r in client.get("/api/robots").json()]
    assert [r.number for r in robots] == [1, 2, 3, 4, 5]
    links = [LinkStats.model_validate(x) for x in client.get("/api/links").json()]
    assert {(x.robot, x.direction) for x in links} == {
        (i, d) for i in range(1, 6) for d in ("robot_to_coach", "coach_to_robot")
    }
    config = DashboardConfig.model_validate(client.get("/api/config").json())
    assert config.viser_url == ":8081" and config.ws_hz == 15.0
    assert client.get("/api/health").json() == {"status": "ok"}


def test_links_prefers_source_method(fake_source_class: type) -> None:
    class WithLinks(fake_source_class):  # type: ignore[misc, valid-type]
        def links(self) -> list[LinkStats]:
            return [LinkStats(robot=9, direction="coach_to_robot", sent=1, delivered=1,
                              dropped_by_impairment=0, rejected=0, retransmitted=0)]

    with TestClient(create_app(WithLinks())) as c:
        assert [x["robot"] for x in c.get("/api/links").json()] == [9]


def test_field_has_the_18_by_12_lines(client: TestClient) -> None:
    field = FieldView.model_validate(client.get("/api/field").json())
    assert (field.length, field.width) == (18.0, 12.0)
    assert field == FieldView.from_geometry(FIELD)
    segments = {tuple(s) for s in field.segments}
    # outer lines and the half-way line
    assert (-9.0, -6.0, 9.0, -6.0) in segments and (-9.0, 6.0, 9.0, 6.0) in segments
    assert (-9.0, -6.0, -9.0, 6.0) in segments and (9.0, -6.0, 9.0, 6.0) in segments
    assert (0.0, -6.0, 0.0, 6.0) in segments
    assert len(field.segments) == 17 and len(field.arcs) == 5 and len(field.posts) == 4
    assert field.arcs[0] == pytest.approx((0.0, 0.0, 2.0, 0.0, 2 * 3.141592653589793))


def test_page_and_static_files_are_local(client: TestClient) -> None:
    page = client.get("/")
    assert page.status_code == 200 and "<canvas" in page.text
    urls = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    assert "/static/app.js" in urls and "/static/style.css" in urls
    for url in urls:
        assert not urlparse(url).netloc, f"page loads {url} from another host"
        assert client.get(url).status_code == 200, url
    js = client.get("/static/app.js").text
    assert "window.tribots" in js and not re.search(r"https?://", js)


@pytest.mark.parametrize("path", ["/docs", "/redoc"])
def test_docs_work_offline(client: TestClient, path: str) -> None:
    page = client.get(path)
    assert page.status_code == 200 and "text/html" in page.headers["content-type"]
    urls = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    urls += re.findall(r"url: '([^']+)'", page.text) + re.findall(r'spec-url="([^"]+)"', page.text)
    assert urls
    for url in urls:
        assert not urlparse(url).netloc, f"{path} loads {url} from another host"
        r = client.get(url)
        assert r.status_code == 200, url
    assert not re.search(r"https?://", page.text)
    scripts = [u for u in urls if u.endswith(".js")]
    assert scripts and all(len(client.get(u).content) > 100_000 for u in scripts)


def test_openapi_lists_routes(client: TestClient) -> None:
    schema = client.get("/openapi.json").json()
    assert {"/api/state", "/api/robots", "/api/links", "/api/field", "/api/health", "/api/config"} <= set(
        schema["paths"]
    )
    components = schema["components"]["schemas"]
    for name in ("TeamSnapshot", "RobotView", "BallView", "FieldView", "LinkStats", "RefereeView", "TruthView"):
        assert name in components
    assert "behavior" in components["RobotView"]["properties"]


def test_websocket_pushes_changing_frames(client: TestClient) -> None:
    with client.websocket_connect("/ws") as ws:
        t0 = time.monotonic()
        frames = [TeamSnapshot.model_validate(ws.receive_json()) for _ in range(4)]
        elapsed = time.monotonic() - t0
    xs = [f.robots[0].x for f in frames]
    assert len(set(xs)) == len(xs), xs
    assert len({f.time for f in frames}) == 4
    assert elapsed < 1.0  # ~3 periods of 1/15 s


def test_disconnecting_client_does_not_break_server(client: TestClient) -> None:
    for _ in range(3):
        with client.websocket_connect("/ws") as ws:
            ws.receive_json()
        # left after one frame, without a close handshake of its own beyond the context exit
    with client.websocket_connect("/ws") as a, client.websocket_connect("/ws") as b:
        assert a.receive_json()["team"] == "blue"
        assert b.receive_json()["team"] == "blue"
    assert client.get("/api/health").status_code == 200
    with client.websocket_connect("/ws") as ws:
        assert len([ws.receive_json() for _ in range(3)]) == 3


def test_rejects_too_slow_push_rate(fake_source: DashboardSource) -> None:
    with pytest.raises(ValueError):
        create_app(fake_source, ws_hz=2.0)


class _StubSocket:
    """Enough of a starlette WebSocket for `serve_snapshots`: sends either succeed or hang."""

    def __init__(self, hang: bool) -> None:
        self.hang = hang
        self.sent: list[str] = []
        self.closed = False
        self.client = None
        self._gone = asyncio.Event()

    async def send_text(self, text: str) -> None:
        if self.hang:
            await asyncio.Event().wait()
        self.sent.append(text)

    async def receive(self) -> dict[str, str]:
        await self._gone.wait()
        return {"type": "websocket.disconnect"}

    async def close(self) -> None:
        self.closed = True

    def leave(self) -> None:
        self._gone.set()


async def test_stuck_client_is_closed_without_stalling_others(fake_source: DashboardSource) -> None:
    cache = _SnapshotCache(fake_source, max_age=0.01)
    stuck, good = _StubSocket(hang=True), _StubSocket(hang=False)
    stuck_task = asyncio.create_task(serve_snapshots(stuck, cache, period=0.02, send_timeout=0.2))  # type: ignore[arg-type]
    good_task = asyncio.create_task(serve_snapshots(good, cache, period=0.02, send_timeout=0.2))  # type: ignore[arg-type]
    await asyncio.wait_for(stuck_task, timeout=2.0)
    assert stuck.closed and not stuck.sent
    n = len(good.sent)
    await asyncio.sleep(0.1)
    assert len(good.sent) > n >= 5  # the good client kept getting frames throughout
    good.leave()
    await asyncio.wait_for(good_task, timeout=1.0)
    assert good.closed


async def test_failing_source_skips_frames_but_keeps_connection(fake_source_class: type) -> None:
    class Flaky(fake_source_class):  # type: ignore[misc, valid-type]
        def snapshot(self) -> TeamSnapshot:
            snap = super().snapshot()
            if self.calls % 2:
                raise RuntimeError("coach hiccup")
            return snap

    cache = _SnapshotCache(Flaky(), max_age=0.0)
    sock = _StubSocket(hang=False)
    task = asyncio.create_task(serve_snapshots(sock, cache, period=0.01, send_timeout=0.5))  # type: ignore[arg-type]
    await asyncio.sleep(0.15)
    sock.leave()
    await asyncio.wait_for(task, timeout=1.0)
    assert len(sock.sent) >= 3


@contextlib.contextmanager
def viser_client(port: int) -> Iterator[Any]:
    """A bare Viser client: the websocket with Viser's subprotocol, and the camera message by
    which a browser's client announces itself (Viser counts a client from then on)."""
    import msgspec
    import viser
    from viser._messages import ViewerCameraMessage
    from websockets.sync.client import connect

    with connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], open_timeout=5.0) as ws:
        camera = ViewerCameraMessage((1.0, 0.0, 0.0, 0.0), (0.0, -10.0, 9.0), 1.0, 0.01, 100.0, 480, 640, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
        ws.send(msgspec.msgpack.encode(camera.as_serializable_dict()))
        yield ws


def test_viser_view_serves_its_client_and_updates_cheaply(fake_source: DashboardSource) -> None:
    view = ViserView(team="blue")
    try:
        port = view.start()
        assert port > 0
        page = httpx.get(view.url, timeout=5.0)
        assert page.status_code == 200 and "<html" in page.text[:200].lower()
        # nobody watching: the snapshots wait, nothing is applied
        assert not view.watched
        view.update(fake_source.snapshot())
        time.sleep(0.3)
        assert view.updates_applied == 0
        # a client connects: the waiting snapshot is applied without another update
        with viser_client(port):
            deadline = time.monotonic() + 5.0
            while view.updates_applied < 1 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert view.watched
            assert view.updates_applied == 1
            snapshots = [fake_source.snapshot() for _ in range(20)]
            t0 = time.perf_counter()
            for snapshot in snapshots:
                view.update(snapshot)
            per_call_ms = (time.perf_counter() - t0) * 1000.0 / len(snapshots)
            assert per_call_ms < 2.0
            deadline = time.monotonic() + 5.0
            while view.updates_applied < 2 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert view.updates_applied >= 2
            # only the newest snapshot is kept: far fewer applications than updates
            time.sleep(0.2)
            assert view.updates_applied < 1 + len(snapshots)
        deadline = time.monotonic() + 5.0
        while view.watched and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not view.watched
        applied = view.updates_applied
        view.update(fake_source.snapshot())
        time.sleep(0.3)
        assert view.updates_applied == applied
    finally:
        view.stop()
    view.stop()  # idempotent
