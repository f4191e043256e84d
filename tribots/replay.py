"""`tribots plot goals`: each goal of a game report as a PNG - the field over the seconds before
the goal (the simulator's `goals[].replay`, truth in the field frame): the ball's way in red,
every robot's way in its team's colour with its shirt number and heading at the goal, a mark
every second with the seconds to the goal.

The report is that of `tribots game --report` (one game) or of `tribots tournament --report`
(every game's report under "reports"). One PNG per goal: `<out>/game-<G>-goal-<K>.png`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from shared.geometry import FIELD

SCALE = 50  # px per m
MARGIN = 1.0  # m around the field
_GREEN, _WHITE, _BALL = (40, 110, 40), (255, 255, 255), (0, 0, 255)
_TEAM = {"blue": (255, 140, 30), "yellow": (0, 220, 255)}  # BGR


def games_of(report: dict[str, Any]) -> list[dict[str, Any]]:
    """The game reports in a game's or a tournament's report."""
    if isinstance(report.get("reports"), list):
        return [r for r in report["reports"] if isinstance(r, dict)]
    return [report]


def draw_goal(goal: dict[str, Any], title: str, seconds: float | None = None) -> np.ndarray:
    """The picture of one goal from its replay (the last `seconds` of it; all when None)."""
    r = goal["replay"]
    hl, hw = FIELD.half_length, FIELD.half_width
    w, h = int((2 * (hl + MARGIN)) * SCALE), int((2 * (hw + MARGIN)) * SCALE) + 40

    def px(x: float, y: float) -> tuple[int, int]:
        return int(round((x + hl + MARGIN) * SCALE)), int(round((hw + MARGIN - y) * SCALE)) + 40

    img = np.full((h, w, 3), _GREEN, np.uint8)
    cv2.rectangle(img, px(-hl, hw), px(hl, -hw), _WHITE, 2)
    cv2.line(img, px(0.0, hw), px(0.0, -hw), _WHITE, 1)
    cv2.circle(img, px(0.0, 0.0), int(FIELD.centre_circle_radius * SCALE), _WHITE, 1)
    gw, pd, pw = FIELD.goal_width / 2.0, FIELD.penalty_area_depth, FIELD.penalty_area_width / 2.0
    for sx in (-1.0, 1.0):
        cv2.rectangle(img, px(sx * hl, pw), px(sx * (hl - pd), -pw), _WHITE, 1)
        cv2.rectangle(img, px(sx * hl, gw), px(sx * (hl + FIELD.goal_depth), -gw), (210, 210, 210), 2)
    times = r["t"]
    t_goal = float(goal.get("time", times[-1] if times else 0.0))
    keep = [i for i, t in enumerate(times) if seconds is None or t >= times[-1] - seconds]
    step = max(1, round(1.0 / (times[1] - times[0]))) if len(times) > 1 and times[1] > times[0] else 10
    for name, poses in r["robots"].items():
        team, _, number = name.partition(".")
        col = _TEAM.get(team, _WHITE)
        pts = [px(poses[i][0], poses[i][1]) for i in keep]
        for a, b in zip(pts, pts[1:]):
            cv2.line(img, a, b, col, 1)
        for j in range(len(keep) - 1, -1, -step):
            cv2.circle(img, pts[j], 3, col, -1)
        if keep:
            x, y, phi = poses[keep[-1]]
            cv2.circle(img, px(x, y), int(0.26 * SCALE), col, 2)
            cv2.line(img, px(x, y), px(x + 0.4 * math.cos(phi), y + 0.4 * math.sin(phi)), col, 2)
            cv2.putText(img, number, px(x + 0.3, y + 0.3), cv2.FONT_HERSHEY_SIMPLEX, 0.6, col, 2)
    ball = [px(*r["ball"][i]) for i in keep]
    for a, b in zip(ball, ball[1:]):
        cv2.line(img, a, b, _BALL, 2)
    for j in range(len(keep) - 1, -1, -step):
        cv2.circle(img, ball[j], 4, _BALL, -1)
        cv2.putText(img, f"{times[keep[j]] - t_goal:.0f}", (ball[j][0] + 5, ball[j][1] - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, _WHITE, 1)
    cv2.putText(img, title, (10, 28), cv2.FONT_HERSHEY_SIMPLEX, 0.65, _WHITE, 2)
    return img


def describe(goal: dict[str, Any]) -> str:
    """One line: time, scorer, who touched last, the last kick, the restart."""
    parts = [f"{goal.get('time', 0.0):.1f} s: goal for {goal.get('team')}"]
    if goal.get("by_team"):
        parts.append(f"last touch {goal['by_team']} {goal.get('by_number')}" + (" (own goal)" if goal.get("own_goal") else ""))
    k = goal.get("kick")
    if k:
        parts.append(f"kick {k['team']} {k['number']} at ({k['x']:.1f}, {k['y']:.1f}) {k['before_s']:.1f} s before")
    rs = goal.get("restart") or {}
    if rs.get("command"):
        parts.append(f"after {rs['command']}" + (f" ({rs['team']})" if rs.get("team") else "") + f" {rs.get('before_s', 0.0):.0f} s before")
    return "; ".join(parts)


def plot_goals(report_path: str, out_dir: str, game: int | None = None, seconds: float | None = None) -> dict[str, Any]:
    """Draw every goal (of game `game` only, if given) of the report into `out_dir`; returns what
    was written. Raises ValueError for a report that is no game report."""
    try:
        report = json.loads(Path(report_path).read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"cannot read the report {report_path}: {e}") from e
    if not isinstance(report, dict):
        raise ValueError(f"{report_path} is not a game or tournament report")
    games = games_of(report)
    if game is not None and not 0 <= game < len(games):
        raise ValueError(f"--game {game}: the report has games 0..{len(games) - 1}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written, without = [], 0
    for gi, g in enumerate(games):
        if game is not None and gi != game:
            continue
        for k, goal in enumerate((g.get("stats") or {}).get("goals") or []):
            if not isinstance(goal, dict) or not isinstance(goal.get("replay"), dict) or not goal["replay"].get("t"):
                without += 1
                continue
            line = describe(goal)
            path = out / f"game-{gi}-goal-{k}.png"
            cv2.imwrite(str(path), draw_goal(goal, f"game {gi} (seed {g.get('seed')}) - {line}", seconds))
            written.append({"game": gi, "goal": k, "png": str(path), "goal_line": line})
    return {"goals": written, "without_replay": without}
