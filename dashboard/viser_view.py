"""A 3D view of a team's snapshot in Viser: the field, the goals, the robots and the ball.

`ViserView` owns a `viser.ViserServer` (which serves its own web client from the installed
package, so no internet is needed). The coach calls `update(snapshot)` at about 10 Hz from its
asyncio loop; that only stores the snapshot and wakes a background thread, which applies the
newest one to the scene (Viser's API is synchronous and sends a message per change).

Nobody watching, nothing is applied: the newest snapshot waits, and a browser that connects
wakes the thread, which applies it at once (the client gets the scene's state on connecting,
then this). Applying costs the coach about as much as all else it does in a game, on a host
whose robots need every cycle; `watched` tells the coach whether to make snapshots for the
view at all.

The scene is in the global field frame of `shared.geometry`, z up: a green carpet with the white
lines, goals with posts, crossbar and nets, the safety wall, the team's robots at their believed
poses as cylinders in the team colour (heading marker and number label), the opponents from the
simulator's truth, the own robots' true poses as faint ghosts, the fused ball as an orange sphere
at its height and the true ball as a wireframe sphere.
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time

import numpy as np
import viser

from shared.geometry import BALL, FIELD, ROBOT, FieldGeometry

from .models import BallView, TeamSnapshot

logger = logging.getLogger(__name__)

TEAM_RGB: dict[str, tuple[int, int, int]] = {"blue": (40, 100, 230), "yellow": (245, 200, 20)}
BALL_RGB = (255, 130, 0)
CARPET_RGB = (46, 125, 50)
WHITE = (245, 245, 245)
LINE_Z = 0.004  # white lines float just above the carpet
ROLE_LABELS = {"goalie": "GK", "defender": "DEF", "supporter": "SUP", "attacker": "ATT"}
_MOVE_EPS = 1e-4  # m / rad: smaller pose changes are not sent


def _yaw(phi: float) -> tuple[float, float, float, float]:
    """Quaternion (w, x, y, z) of a rotation by `phi` about +z."""
    return (math.cos(phi / 2.0), 0.0, 0.0, math.sin(phi / 2.0))


def _free_port(host: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class _RobotNode:
    """The scene nodes of one robot: a frame (moved as a whole) with body, heading marker, label."""

    def __init__(self, server: viser.ViserServer, name: str, team: str, number: int, ghost: bool) -> None:
        r, h = ROBOT.radius, ROBOT.height
        rgb = TEAM_RGB.get(team, (200, 200, 200))
        self.frame = server.scene.add_frame(name, show_axes=False)
        server.scene.add_cylinder(
            f"{name}/body",
            radius=r,
            height=h,
            color=rgb,
            position=(0.0, 0.0, h / 2.0),
            wireframe=ghost,
            opacity=0.35 if ghost else None,
            cast_shadow=not ghost,
        )
        server.scene.add_box(
            f"{name}/heading",
            color=(30, 30, 30) if not ghost else rgb,
            dimensions=(0.10, 0.30, 0.12),
            position=(r - 0.03, 0.0, 0.55 * h),
            opacity=0.35 if ghost else None,
        )
        self.label = None
        if not ghost:
            self.label = server.scene.add_label(
                f"{name}/label", str(number), position=(0.0, 0.0, h + 0.15), anchor="bottom-center"
            )
        self.pose = (math.nan, math.nan, math.nan)
        self.text = str(number)
        self.visible = True

    def show(self, x: float, y: float, phi: float, text: str | None = None) -> None:
        if not self.visible:
            self.frame.visible = True
            self.visible = True
        ox, oy, ophi = self.pose
        if not (abs(x - ox) < _MOVE_EPS and abs(y - oy) < _MOVE_EPS):
            self.frame.position = (x, y, 0.0)
        if not abs(phi - ophi) < _MOVE_EPS:
            self.frame.wxyz = _yaw(phi)
        self.pose = (x, y, phi)
        if self.label is not None and text is not None and text != self.text:
            self.label.text = text
            self.text = text

    def hide(self) -> None:
        if self.visible:
            self.frame.visible = False
            self.visible = False


class ViserView:
    """The Viser 3D view of one team's snapshots. `start()`, then `update()` often, `stop()` at the end."""

    def __init__(
        self, host: str = "127.0.0.1", port: int = 0, team: str = "blue", field: FieldGeometry = FIELD
    ) -> None:
        self.host = host
        self.team = team
        self.field = field
        self._requested_port = port
        self._server: viser.ViserServer | None = None
        self._robots: dict[tuple[str, str, int], _RobotNode] = {}
        self._ball: viser.IcosphereHandle | None = None
        self._true_ball: viser.IcosphereHandle | None = None
        self._status: viser.GuiMarkdownHandle | None = None
        self._status_text = ""
        self._lock = threading.Lock()
        self._pending: TeamSnapshot | None = None
        self._wake = threading.Event()
        self._stopping = threading.Event()
        self._thread: threading.Thread | None = None
        self.updates_applied = 0
        self.last_apply_ms = 0.0

    # ------------------------------------------------------------------ lifecycle

    @property
    def port(self) -> int:
        """The port the server is bound to (0 before `start()`)."""
        return self._server.get_port() if self._server is not None else 0

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        return f"http://{host}:{self.port}/"

    def start(self) -> int:
        """Start the server, build the static scene and the update thread; returns the port."""
        if self._server is not None:
            return self.port
        server = viser.ViserServer(host=self.host, port=self._requested_port, label=f"tribots {self.team}", verbose=False)
        if server.get_port() == 0:  # an older viser that cannot report an ephemeral port
            server.stop()
            server = viser.ViserServer(host=self.host, port=_free_port(self.host), label=f"tribots {self.team}", verbose=False)
        self._server = server
        self._build_static_scene(server)
        server.on_client_connect(lambda _client: self._wake.set())  # apply the waiting snapshot now
        self._thread = threading.Thread(target=self._run, name=f"viser-view-{self.team}", daemon=True)
        self._thread.start()
        logger.info("viser 3D view of %s at %s", self.team, self.url)
        return self.port

    def stop(self) -> None:
        """Stop the update thread and the server. Idempotent."""
        self._stopping.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        if self._server is not None:
            self._server.stop()
            self._server = None
        self._robots.clear()

    @property
    def watched(self) -> bool:
        """Whether a browser is connected to the view."""
        server = self._server
        return server is not None and bool(server.get_clients())

    def update(self, snapshot: TeamSnapshot) -> None:
        """Show `snapshot` (soon, on the update thread). Cheap: only the newest one is kept."""
        with self._lock:
            self._pending = snapshot
        self._wake.set()

    # ------------------------------------------------------------------ update thread

    def _run(self) -> None:
        while not self._stopping.is_set():
            self._wake.wait(timeout=0.5)
            self._wake.clear()
            if self._stopping.is_set():
                return
            if not self.watched:  # the snapshot waits for a client (see the module's text)
                continue
            with self._lock:
                snapshot, self._pending = self._pending, None
            if snapshot is None:
                continue
            t0 = time.perf_counter()
            try:
                self._apply(snapshot)
            except Exception:
                if self._stopping.is_set():
                    return
                logger.exception("viser view update failed")
                continue
            self.last_apply_ms = (time.perf_counter() - t0) * 1000.0
            self.updates_applied += 1

    def _robot(self, kind: str, team: str, number: int) -> _RobotNode:
        key = (kind, team, number)
        node = self._robots.get(key)
        if node is None:
            assert self._server is not None
            node = _RobotNode(self._server, f"/robots/{kind}/{team}/{number}", team, number, ghost=kind == "ghost")
            self._robots[key] = node
        return node

    @staticmethod
    def _place_ball(handle: viser.IcosphereHandle, ball: BallView | None) -> None:
        if ball is None:
            if handle.visible:
                handle.visible = False
            return
        handle.position = (ball.x, ball.y, max(ball.z, BALL.radius * 0.5))
        if not handle.visible:
            handle.visible = True

    def _apply(self, snapshot: TeamSnapshot) -> None:
        server = self._server
        if server is None:
            return
        seen: set[tuple[str, str, int]] = set()
        with server.atomic():
            for robot in snapshot.robots:
                role = ROLE_LABELS.get(robot.role.lower(), robot.role[:3].upper())
                text = f"{robot.number} {role}" + (" C" if robot.captain else "")
                self._robot("belief", robot.team, robot.number).show(robot.x, robot.y, robot.phi, text)
                seen.add(("belief", robot.team, robot.number))
            truth = snapshot.truth
            if truth is not None:
                for pose in truth.robots:
                    kind = "ghost" if pose.team == snapshot.team else "truth"
                    self._robot(kind, pose.team, pose.number).show(pose.x, pose.y, pose.phi, str(pose.number))
                    seen.add((kind, pose.team, pose.number))
            for key, node in self._robots.items():
                if key not in seen:
                    node.hide()
            if self._ball is not None:
                self._place_ball(self._ball, snapshot.ball)
            if self._true_ball is not None:
                self._place_ball(self._true_ball, truth.ball if truth is not None else None)
        if self._status is not None:
            minutes, seconds = divmod(snapshot.time, 60.0)
            score = " : ".join(str(snapshot.score.get(t, 0)) for t in ("blue", "yellow"))
            text = (
                f"**{snapshot.team}** — blue {score} yellow  \n"
                f"{int(minutes)}:{int(seconds):02d} {'2nd' if snapshot.second_half else '1st'} half, "
                f"{snapshot.mode}, referee {snapshot.referee.last}"
            )
            if text != self._status_text:
                self._status.content = text
                self._status_text = text

    # ------------------------------------------------------------------ static scene

    def _build_static_scene(self, server: viser.ViserServer) -> None:
        f = self.field
        hl, hw, b = f.half_length, f.half_width, f.border
        scene = server.scene
        scene.set_up_direction("+z")
        server.initial_camera.position = (0.0, -hw - 6.5, 9.0)
        server.initial_camera.look_at = (0.0, 0.0, 0.0)

        scene.add_box(
            "/field/floor",
            color=(70, 70, 70),
            dimensions=(f.length + 2 * b + 4.0, f.width + 2 * b + 4.0, 0.02),
            position=(0.0, 0.0, -0.03),
            cast_shadow=False,
        )
        scene.add_box(
            "/field/carpet",
            color=CARPET_RGB,
            dimensions=(f.length + 2 * b, f.width + 2 * b, 0.02),
            position=(0.0, 0.0, -0.01),
            cast_shadow=False,
        )
        # the wall closing the safety area
        wall_h, wall_t = 0.2, 0.05
        for name, dims, pos in (
            ("s", (f.length + 2 * b, wall_t, wall_h), (0.0, -hw - b, wall_h / 2)),
            ("n", (f.length + 2 * b, wall_t, wall_h), (0.0, hw + b, wall_h / 2)),
            ("w", (wall_t, f.width + 2 * b, wall_h), (-hl - b, 0.0, wall_h / 2)),
            ("e", (wall_t, f.width + 2 * b, wall_h), (hl + b, 0.0, wall_h / 2)),
        ):
            scene.add_box(f"/field/wall_{name}", color=(90, 70, 50), dimensions=dims, position=pos)

        # white lines: segments, arcs as polylines
        segments, arcs = f.lines()
        pieces: list[tuple[tuple[float, float], tuple[float, float]]] = [
            ((s.x0, s.y0), (s.x1, s.y1)) for s in segments
        ]
        for a in arcs:
            n = max(8, int(abs(a.a1 - a.a0) * a.r / 0.1))
            angles = np.linspace(a.a0, a.a1, n + 1)
            xs, ys = a.cx + a.r * np.cos(angles), a.cy + a.r * np.sin(angles)
            pieces += [((xs[i], ys[i]), (xs[i + 1], ys[i + 1])) for i in range(n)]
        points = np.array([[[x0, y0, LINE_Z], [x1, y1, LINE_Z]] for (x0, y0), (x1, y1) in pieces], dtype=np.float32)
        scene.add_line_segments("/field/lines", points, WHITE, thickness=f.line_width, thickness_units="world")
        scene.add_icosphere("/field/centre_spot", radius=f.line_width, color=WHITE, position=(0.0, 0.0, 0.0), subdivisions=1)

        self._build_goals(server)

        r = BALL.radius
        self._ball = scene.add_icosphere("/ball/belief", radius=r, color=BALL_RGB, position=(0.0, 0.0, r), visible=False)
        self._true_ball = scene.add_icosphere(
            "/ball/truth", radius=r * 1.05, color=(255, 255, 255), wireframe=True, position=(0.0, 0.0, r), visible=False
        )
        self._status = server.gui.add_markdown(f"**{self.team}** — waiting for the coach")

    def _build_goals(self, server: viser.ViserServer) -> None:
        f = self.field
        scene = server.scene
        hl, gh, d, pr = f.half_length, f.goal_height, f.goal_depth, f.post_radius
        gy = f.goal_width / 2.0 + pr  # post centres
        for side, name in ((-1.0, "west"), (1.0, "east")):
            x = side * hl
            for (px, py) in f.posts():
                if math.copysign(1.0, px) == side:
                    scene.add_cylinder(
                        f"/goals/{name}/post_{'l' if py > 0 else 'r'}",
                        radius=pr,
                        height=gh,
                        color=WHITE,
                        position=(px, py, gh / 2.0),
                    )
            scene.add_box(
                f"/goals/{name}/crossbar",
                color=WHITE,
                dimensions=(2 * pr, 2 * gy + 2 * pr, 2 * pr),
                position=(x, 0.0, gh),
            )
            # net frame: back posts, back bar, roof and ground edges, then a mesh on the net
            xb = x + side * d
            frame = [
                ((xb, -gy, 0.0), (xb, -gy, gh)),
                ((xb, gy, 0.0), (xb, gy, gh)),
                ((xb, -gy, gh), (xb, gy, gh)),
                ((x, -gy, gh), (xb, -gy, gh)),
                ((x, gy, gh), (xb, gy, gh)),
                ((x, -gy, 0.0), (xb, -gy, 0.0)),
                ((x, gy, 0.0), (xb, gy, 0.0)),
                ((xb, -gy, 0.0), (xb, gy, 0.0)),
            ]
            scene.add_line_segments(
                f"/goals/{name}/frame", np.array(frame, dtype=np.float32), (225, 225, 225), thickness=0.03
            )
            mesh: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = []
            step = 0.125
            for y in np.arange(-gy + step, gy, step):  # back net verticals, roof cross lines
                mesh.append(((xb, y, 0.0), (xb, y, gh)))
                mesh.append(((x, y, gh), (xb, y, gh)))
            for z in np.arange(step, gh, step):  # back net horizontals, side nets
                mesh.append(((xb, -gy, z), (xb, gy, z)))
                mesh.append(((x, -gy, z), (xb, -gy, z)))
                mesh.append(((x, gy, z), (xb, gy, z)))
            for t in np.arange(step, d, step):  # side net verticals, roof lengthwise
                xt = x + side * t
                mesh.append(((xt, -gy, 0.0), (xt, -gy, gh)))
                mesh.append(((xt, gy, 0.0), (xt, gy, gh)))
                mesh.append(((xt, -gy, gh), (xt, gy, gh)))
            scene.add_line_segments(
                f"/goals/{name}/net", np.array(mesh, dtype=np.float32), (190, 190, 190), thickness=0.008
            )
