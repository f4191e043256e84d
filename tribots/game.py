"""`tribots game`: a whole game in one command. Starts the simulator, a coach per team and
2 x N robots as separate OS processes on loopback, prints where the dashboards are, and on
Ctrl-C or at the end of the duration stops every process it started (SIGTERM, then SIGKILL
after a grace period; children also die with the launcher through PR_SET_PDEATHSIG).

Every process gets the same generated configuration file in the run directory and writes its
log and, at exit, its statistics there; `--report` merges them into one JSON report.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from collections.abc import Callable
from typing import Any

from shared.config import TribotsConfig, configured_api_token, dump_toml
from shared.geometry import TEAMS

log = logging.getLogger("tribots.game")


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def port_free(port: int, kind: int = socket.SOCK_STREAM) -> bool:
    with socket.socket(socket.AF_INET, kind) as s:
        try:
            s.bind(("127.0.0.1", port))
            return True
        except OSError:
            return False


def prepare(cfg: TribotsConfig, http_port: int = 8001, headless: bool = False) -> TribotsConfig:
    """Give every process of a local game its own free ports."""
    d = cfg.model_dump()
    d["sim"]["host"] = "127.0.0.1"
    d["sim"]["port"] = free_port(socket.SOCK_DGRAM)
    d["sim"]["refbox_port"] = free_port()
    for i, team in enumerate(TEAMS):
        t = d["teams"][team]
        t["coach_host"] = "127.0.0.1"
        t["coach_port"] = free_port(socket.SOCK_DGRAM)
        if d["sim"]["auto_referee"]:
            t["refbox"] = None  # the simulator's referee, on its new port
        want = http_port + i if http_port else 0
        t["http_port"] = want if want and port_free(want) else free_port()
        t["viser_port"] = free_port()
        if configured_api_token(t.get("api_token"), team) is None:
            t["api_token"] = secrets.token_urlsafe(18)  # the dashboard link below carries it
    if headless:
        d["coach"]["viser"] = False
    return TribotsConfig.model_validate(d)


class Game:
    def __init__(self, cfg: TribotsConfig, run_dir: Path, headless: bool) -> None:
        self.cfg = cfg
        self.run_dir = run_dir
        self.headless = headless
        self.procs: list[tuple[str, subprocess.Popen]] = []
        self.config_path = run_dir / "config.toml"
        self.config_path.write_text(dump_toml(cfg))

    def _spawn(self, name: str, args: list[str]) -> subprocess.Popen:
        env = {**os.environ, "TRIBOTS_PDEATHSIG": "1", "PYTHONUNBUFFERED": "1"}
        logf = open(self.run_dir / f"{name}.log", "wb")
        p = subprocess.Popen(
            [sys.executable, "-m", "tribots.cli", *args, "--config", str(self.config_path)],
            stdout=logf, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env,
        )
        logf.close()
        self.procs.append((name, p))
        return p

    def start(self) -> subprocess.Popen:
        sim = self._spawn("sim", ["sim", "--result", str(self.run_dir / "sim.json")])
        for team in TEAMS:
            extra = ["--no-dashboard"] if self.headless else []
            self._spawn(f"coach-{team}", ["coach", "--team", team, "--stats", str(self.run_dir / f"coach-{team}.json"), *extra])
        for team in TEAMS:
            for n in range(1, self.cfg.game.team_size + 1):
                self._spawn(f"robot-{team}-{n}", ["robot", "--team", team, "--number", str(n), "--stats", str(self.run_dir / f"robot-{team}-{n}.json")])
        return sim

    def pids(self) -> dict[str, int]:
        return {name: p.pid for name, p in self.procs}

    def stop(self, names: list[str] | None = None, grace: float = 8.0) -> None:
        targets = [(n, p) for n, p in self.procs if names is None or n in names]
        for _, p in targets:
            if p.poll() is None:
                try:
                    p.send_signal(signal.SIGTERM)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + grace
        for name, p in targets:
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                log.warning("%s did not stop in time; killing it", name)
                p.kill()
                p.wait()

    def failed(self) -> list[str]:
        return [n for n, p in self.procs if p.poll() not in (None, 0, -signal.SIGTERM)]

    def play_out(self, sim: subprocess.Popen, stopped: Callable[[], bool]) -> str | None:
        """Wait until the simulator ends the game (or `stopped()` turns true, or another process
        fails), then stop the simulator and everyone else; returns what went wrong, if anything."""
        error = None
        try:
            while not stopped() and sim.poll() is None:
                bad = [n for n in self.failed() if n != "sim"]
                if bad:
                    error = f"{', '.join(bad)} exited with an error; see {self.run_dir}"
                    break
                time.sleep(0.2)
            if sim.poll() is not None and sim.returncode not in (0, -signal.SIGTERM):
                error = f"the simulator failed (exit {sim.returncode}); see {self.run_dir / 'sim.log'}"
            self.stop(["sim"])
            # the coaches first: a stopping coach still retransmits the referee commands the
            # robots have not acknowledged (the game's last, STOP and END_GAME, go out as the
            # simulator exits), so the robots must still be there to receive them
            self.stop([n for n, _ in self.procs if n.startswith("coach-")])
            self.stop()
        finally:
            self.stop(grace=2.0)
        return error


def wait_listening(ports: list[int], procs: list[subprocess.Popen], timeout: float = 100.0) -> bool:
    """Wait until every TCP port on loopback accepts connections (the dashboards are up). On a
    machine running five tournaments on two cores the coaches took longer than 60 s: the
    addresses printed before their servers listened, and a browser opening them was refused."""
    deadline = time.monotonic() + timeout
    pending = list(ports)
    while pending and time.monotonic() < deadline:
        if any(p.poll() is not None for p in procs):
            return False
        port = pending[0]
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.2):
                pending.pop(0)
        except OSError:
            time.sleep(0.1)
    return not pending


def _read(path: Path) -> dict[str, Any] | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def build_report(cfg: TribotsConfig, run_dir: Path) -> dict[str, Any]:
    """Merge the processes' statistics into the game report."""
    sim = _read(run_dir / "sim.json") or {}
    coaches = {t: _read(run_dir / f"coach-{t}.json") or {} for t in TEAMS}
    n_cmds = len(sim.get("referee_commands", []))
    robots, links = [], []
    robot_cpu: list[float] = []
    for team in TEAMS:
        coach_robots = coaches[team].get("robots", {})
        for n in range(1, cfg.game.team_size + 1):
            r = _read(run_dir / f"robot-{team}-{n}.json") or {}
            if r.get("cpu_s_playing") is not None:
                robot_cpu.append(r["cpu_s_playing"])
            c = coach_robots.get(str(n), {})
            received = r.get("referee_received", [])
            robots.append({
                "team": team,
                "number": n,
                "cycles": r.get("cycles", 0),
                "deadline_misses": r.get("deadline_misses", 0),
                "compute_ms_p50": r.get("compute_ms_p50"),
                "compute_ms_p99": r.get("compute_ms_p99"),
                "components_ms": r.get("components_ms"),
                "behavior_cpu_ms": r.get("behavior_cpu_ms"),
                "cpu_s_playing": r.get("cpu_s_playing"),
                "pose_error_m_mean": c.get("pose_error_m_mean"),
                "pose_error_m_p95": c.get("pose_error_m_p95"),
                "pose_error_episodes": c.get("pose_error_episodes", []),  # times the belief was over 0.5 m off
                "pose_error_episodes_not_kept": c.get("pose_error_episodes_not_kept", 0),
                "ball_error_m_mean": c.get("ball_error_m_mean"),
                "ball_error_m_p95": c.get("ball_error_m_p95"),
                "path_m": sim.get("robot_path_m", {}).get(f"{team}.{n}"),
                "referee_commands_received": len(received),
                "referee_commands_missing": sorted(set(range(n_cmds)) - set(received)),
                "frames_skipped": r.get("frames_skipped"),
                "role": c.get("role") or r.get("role"),
                "coach_dropouts": c.get("dropouts"),  # times the coach took it for gone
            })
            up, down = c.get("up", {}), c.get("down", {})
            ru, rd = r.get("link_up", {}), r.get("link_down", {})
            # each figure from the side that counts it: the sender's counters and impairment, the
            # receiver's deliveries, rejections and one-way latency (whole run, shared clock)
            links.append({
                "team": team, "robot": n, "direction": "robot_to_coach",
                "sent": ru.get("sent", 0), "delivered": up.get("delivered", 0),
                "dropped_by_impairment": ru.get("dropped_by_impairment", 0),
                "rejected": up.get("rejected", 0), "retransmitted": ru.get("retransmitted", 0),
                "rate_limited": ru.get("rate_limited", 0),
                "latency_ms_p50": up.get("latency_ms_p50"), "latency_ms_p99": up.get("latency_ms_p99"),
                "state_age_s": up.get("state_age_s"),
                "impairment": ru.get("impairment", up.get("impairment")),
                "impairment_version": ru.get("impairment_version", 0),
            })
            links.append({
                "team": team, "robot": n, "direction": "coach_to_robot",
                "sent": down.get("sent", 0), "delivered": rd.get("delivered", 0),
                "dropped_by_impairment": down.get("dropped_by_impairment", 0),
                "rejected": rd.get("rejected", 0), "retransmitted": down.get("retransmitted", 0),
                "rate_limited": down.get("rate_limited", 0),
                "latency_ms_p50": rd.get("latency_ms_p50"), "latency_ms_p99": rd.get("latency_ms_p99"),
                "state_age_s": down.get("state_age_s"),
                "impairment": down.get("impairment"),
                "impairment_version": down.get("impairment_version", 0),
            })
    steps = sim.get("steps") or 0
    coach_cpu = [c for c in (coaches[t].get("cpu_s_playing") for t in TEAMS) if c is not None]

    def per_step(xs: list[float]) -> float | None:
        return round(1000.0 * sum(xs) / steps, 3) if steps and xs else None

    return {
        "score": sim.get("score", {"blue": 0, "yellow": 0}),
        "duration_s": sim.get("duration_s", 0.0),
        "mode": cfg.game.mode,
        "seed": cfg.game.seed,
        "team_size": cfg.game.team_size,
        "behaviors": {t: (cfg.teams[t].behavior or cfg.robot.behavior) if t in cfg.teams else cfg.robot.behavior for t in TEAMS},
        "wall_s": sim.get("wall_s"),
        "speedup": sim.get("speedup"),
        "step_timeouts": sim.get("step_timeouts"),
        # CPU milliseconds per simulated step while the game ran, summed over processes of a kind
        "cpu_ms_per_step": {
            "sim": per_step([sim["cpu_s_playing"]] if sim.get("cpu_s_playing") is not None else []),
            "robots": per_step(robot_cpu),
            "coaches": per_step(coach_cpu),
        },
        "ball_path_m": sim.get("ball_path_m"),
        "stats": sim.get("stats"),  # possession, passes, shots, set plays per team (sim/stats.py)
        "legality": sim.get("legality"),  # set pieces started legally, or forced with robots out of place (whose)
        "stopped_robot_s": sim.get("stopped_robot_s"),  # per team: robot seconds standing still (beyond a second) in play
        "robot_stops": sim.get("robot_stops"),  # the same per robot, as intervals [from, to] of simulated time
        "referee_commands": sim.get("referee_commands", []),
        "robots": robots,
        "links": links,
        "coaches": {t: {k: v for k, v in coaches[t].items() if k != "robots"} for t in TEAMS},
        "sim_rejected": sim.get("rejected"),
        "impairment": cfg.impairment.model_dump(),
    }


START_TRIES = 3  # a game whose processes fail before it starts is tried this often, with fresh ports


def started(report: dict[str, Any]) -> bool:
    """Whether the game's simulation ran at all (its clock advanced)."""
    wall = report.get("wall_s")
    return isinstance(wall, (int, float)) and wall > 0.0


def play_until_started(attempt: Callable[[Path], tuple[dict[str, Any], str | None]], run_dir: Path, stopped: Callable[[], bool],
                       tries: int = START_TRIES, on_retry: Callable[[Path, str], None] | None = None) -> tuple[dict[str, Any], str | None, Path]:
    """`attempt(run_dir)` -> (report, error) plays a game; when it fails before it started (a
    process could not start: typically a port that `prepare` found free was taken before the
    process bound it, by another program or by a socket of the game's own that the system gave
    that port), it is played again in ``<run_dir>-retry<k>`` (the attempt gives it fresh ports),
    up to `tries` times; `on_retry(run_dir, error)` before each new try. Returns the report, the
    error and the run directory of the last try."""
    report: dict[str, Any] = {}
    error: str | None = None
    where = run_dir
    for k in range(tries):
        where = run_dir if k == 0 else run_dir.with_name(f"{run_dir.name}-retry{k}")
        report, error = attempt(where)
        if error is None or started(report) or stopped() or k == tries - 1:
            break
        if on_retry is not None:
            on_retry(where, error)
    return report, error, where


def run_game(cfg: TribotsConfig, a: argparse.Namespace) -> int:
    """`tribots game`: play one game, again with fresh ports if it fails before it started
    (`play_until_started`)."""
    run_dir = Path(a.run_dir) if a.run_dir else Path(tempfile.mkdtemp(prefix="tribots-game-"))
    interrupted = False

    def on_signal(signum: int, _frame: Any) -> None:
        nonlocal interrupted
        interrupted = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        report, error, _ = play_until_started(
            lambda where: _play_once(prepare(cfg, a.http_port, a.headless), where, a, lambda: interrupted), run_dir, lambda: interrupted,
            on_retry=lambda where, err: log.warning("the game failed before it started (%s); trying again with fresh ports", err))
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    rc = 0
    if error:
        log.error("%s", error)
        rc = 1
    if a.report:
        Path(a.report).write_text(json.dumps(report, indent=1))
    print(f"final score: blue {report['score']['blue']} : {report['score']['yellow']} yellow "
          f"({report['duration_s']} s simulated, {report.get('wall_s')} s wall)", flush=True)
    return rc


def _play_once(cfg: TribotsConfig, run_dir: Path, a: argparse.Namespace, stopped: Callable[[], bool]) -> tuple[dict[str, Any], str | None]:
    """`tribots game`'s try of the prepared `cfg`: `play`, printing where its logs and dashboards are."""
    return play(cfg, run_dir, stopped, a.headless, lambda game: _announce(cfg, run_dir, a.headless, game))


def play(cfg: TribotsConfig, run_dir: Path, stopped: Callable[[], bool], headless: bool = True,
         on_start: Callable[[Game], None] | None = None) -> tuple[dict[str, Any], str | None]:
    """One game in `run_dir`: start its processes, `on_start(game)` once they run, play it out
    (`stopped()` is polled: when it turns true the game is stopped early); its report and the
    error, if any."""
    run_dir.mkdir(parents=True, exist_ok=True)
    game = Game(cfg, run_dir, headless)
    sim = game.start()
    if on_start is not None:
        on_start(game)
    error = game.play_out(sim, stopped)
    return build_report(cfg, run_dir), error


def _announce(cfg: TribotsConfig, run_dir: Path, headless: bool, game: Game) -> None:
    """Print where the game's logs and (waited for) dashboards are."""
    g = cfg.game
    print(f"tribots game: {g.team_size} vs {g.team_size}, {g.mode}, seed {g.seed}, "
          f"{'%.0f s' % g.duration_s if g.duration_s else 'until Ctrl-C'}; logs in {run_dir}", flush=True)
    if headless:
        return
    coaches = [p for n, p in game.procs if n.startswith("coach")]
    if not wait_listening([cfg.team(t).http_port for t in TEAMS], coaches):
        log.error("the dashboards did not come up; see the coach logs in %s", run_dir)
    for team in TEAMS:
        t = cfg.team(team)
        token = configured_api_token(t.api_token, team)
        print(f"  {team:6s} dashboard: http://127.0.0.1:{t.http_port}/#token={token}   3D view: http://127.0.0.1:{t.viser_port}/"
              f"   API docs: http://127.0.0.1:{t.http_port}/docs", flush=True)
