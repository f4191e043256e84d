"""`tribots tournament`: N lock-step headless games of a strategy against an opponent (by default
the spine's `simple_play`, "baseline"), one after another, and their figures (issue 4): goals
for and against from the strategy's view, the mean goal difference, possession share, passes
tried and completed, shots and set plays executed (definitions in `sim/stats.py`), and the set
pieces the referee had to start by force with a team's robots out of place (`sim/referee.py`).

Game i is seeded S + i; the strategy plays blue in even games and yellow in odd ones, so that
neither side's kick-off or start positions favour it. Each game is a `tribots game`: the
simulator, two coaches and 2 x K robots as separate processes (`tribots.game.Game`), the teams'
behaviours set through `teams.<team>.behavior`. Progress goes to stderr, the table (or, with
`--json`, one JSON object) to stdout. Ctrl-C stops the running game and every process of it,
then reports the games already finished.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from collections.abc import Callable
from typing import Any

from shared.config import TribotsConfig
from shared.geometry import TEAMS, other_team
from shared.strategy import starting_parameters
from tribots.game import START_TRIES, play, play_until_started, prepare

BASELINE = "simple_play"  # the spine's simple way of playing
STRATEGY = "tribots"  # the full strategy of issue 4
FIGURES = ("possession", "territory", "passes_tried", "passes_completed", "passes_intercepted", "shots", "kicks", "set_plays", "set_plays_executed")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--games", type=int, default=10, help="games to play (default 10)")
    p.add_argument("--seed", type=int, default=1, help="game i is seeded S + i")
    p.add_argument("--strategy", default=STRATEGY, help=f"behaviour name of the strategy under test (default {STRATEGY})")
    p.add_argument("--vs", default="baseline", help=f"the opponent's behaviour; baseline: {BASELINE}")
    p.add_argument("--duration", type=float, default=600.0, help="simulated seconds per game, two halves (default 600)")
    p.add_argument("--half-length", type=float, help="seconds per half (default: half the duration)")
    p.add_argument("--team-size", type=int, help="robots per team (default: the configuration's, 5)")
    p.add_argument("--json", action="store_true", help="print one JSON object (progress still goes to stderr)")
    p.add_argument("--report", help="also write the JSON, with every game's full report, here")
    p.add_argument("--run-dir", help="where each game's processes' logs go (default: a new temporary directory)")
    p.add_argument("--strategy-params", nargs="+", metavar="NAME=VALUE", default=[],
                   help="the strategy team's live strategy parameters at the start, e.g. formation=offensive "
                   "pass_readiness=0.3 (shared.strategy.StrategyParameters; the opponent plays the defaults)")


def _progress(msg: str) -> None:
    print(f"tournament: {msg}", file=sys.stderr, flush=True)


def check(a: argparse.Namespace, known: list[str]) -> str | None:
    """What is wrong with the arguments, or None."""
    if a.games < 1:
        return f"--games must be at least 1, got {a.games}"
    if a.duration <= 0:
        return f"--duration must be positive, got {a.duration}"
    if a.team_size is not None and a.team_size < 1:
        return f"--team-size must be at least 1, got {a.team_size}"
    for flag, name in (("--strategy", a.strategy), ("--vs", opponent_name(a.vs))):
        if name not in known:
            return f"{flag}: no behaviour named {name!r}; known: {', '.join(known)}"
    return None


def strategy_params(pairs: list[str]) -> dict[str, Any]:
    """NAME=VALUE pairs as strategy parameters (numbers where they parse as numbers), validated
    whole; raises ValueError naming what is wrong."""
    from pydantic import ValidationError

    from shared.strategy import StrategyParameters

    out: dict[str, Any] = {}
    for pair in pairs:
        name, eq, value = pair.partition("=")
        if not eq or not name:
            raise ValueError(f"--strategy-params: {pair!r} is not NAME=VALUE")
        try:
            out[name] = float(value)
        except ValueError:
            out[name] = value
    try:
        StrategyParameters.model_validate(out)
    except ValidationError as e:
        raise ValueError("--strategy-params: " + "; ".join(f"{'.'.join(map(str, err['loc']))}: {err['msg']}" for err in e.errors())) from None
    return out


def opponent_name(vs: str) -> str:
    return BASELINE if vs == "baseline" else vs


def game_config(base: TribotsConfig, seed: int, strategy_team: str, strategy: str, opponent: str,
                params: dict[str, Any] | None = None) -> TribotsConfig:
    d = base.model_dump()
    d["game"].update(seed=seed, mode="lockstep")
    d["teams"][strategy_team].update(behavior=strategy, strategy=dict(params or {}))
    d["teams"][other_team(strategy_team)].update(behavior=opponent, strategy={})
    return prepare(TribotsConfig.model_validate(d), http_port=0, headless=True)


def play_game(make_cfg: Callable[[], TribotsConfig], run_dir: Path, stopped: Callable[[], bool], tries: int = START_TRIES) -> tuple[dict[str, Any], str | None, Path]:
    """`play` a game, again with a fresh configuration (`make_cfg()`, new ports) if it fails
    before it started (`play_until_started`). Returns the report, the error, and the run
    directory of the last try."""
    return play_until_started(lambda where: play(make_cfg(), where, stopped), run_dir, stopped, tries,
                              lambda where, error: _progress(f"{where.name} failed before it started ({error}); trying again with fresh ports"))


def summarize(i: int, seed: int, strategy_team: str, report: dict[str, Any], error: str | None) -> dict[str, Any]:
    """A game's figures from the strategy's view."""
    opp = other_team(strategy_team)
    score = report.get("score", {})
    gf, ga = int(score.get(strategy_team, 0)), int(score.get(opp, 0))
    teams = (report.get("stats") or {}).get("teams", {})
    mine, theirs = teams.get(strategy_team, {}), teams.get(opp, {})
    out: dict[str, Any] = {
        "game": i,
        "seed": seed,
        "strategy_team": strategy_team,
        "opponent_team": opp,
        "score": {t: int(score.get(t, 0)) for t in TEAMS},
        "goals_for": gf,
        "goals_against": ga,
        "goal_difference": gf - ga,
        "result": "win" if gf > ga else "draw" if gf == ga else "loss",
    }
    for k in FIGURES:
        out[k] = mine.get(k, 0)
    out["opponent"] = {k: theirs.get(k, 0) for k in FIGURES}
    out["shot_outcomes"] = dict(mine.get("shot_outcomes") or {})
    out["opponent"]["shot_outcomes"] = dict(theirs.get("shot_outcomes") or {})
    out["goals"] = [goal_view(g, strategy_team) for g in (report.get("stats") or {}).get("goals", [])]
    out["shot_log"] = [shot_view(x, strategy_team) for x in (report.get("stats") or {}).get("shots", [])]
    # set pieces the referee had to start by force with a team's robots out of place (`sim.referee`)
    legality = report.get("legality") or {}
    offences = legality.get("offences") or {}
    out["set_piece_offences"] = int(offences.get(strategy_team, 0))
    out["opponent"]["set_piece_offences"] = int(offences.get(opp, 0))
    out["forced_starts"] = list(legality.get("forced") or [])
    out.update(
        duration_s=report.get("duration_s"),
        wall_s=report.get("wall_s"),
        speedup=report.get("speedup"),
        step_timeouts=report.get("step_timeouts"),
        error=error,
    )
    return out


SET_PIECE_GOAL_S = 10.0  # s: a goal this soon after the START of a set piece came from it


def goal_view(g: dict[str, Any], strategy_team: str) -> dict[str, Any]:
    """A goal of the simulator's log (`sim.stats`) from the strategy's view: ``for`` (scored by
    the strategy) and ``from``: "own goal" (the conceding team touched the ball last and no
    shot of the scorers was deflected), the set piece it came from (scored within
    `SET_PIECE_GOAL_S` of its START: "CORNER (own)", "GOALKICK (opponent)", "DROP_BALL", ...;
    "own" is the strategy's set piece, for goals against too) or "open play"."""
    restart = g.get("restart") or {}
    since = restart.get("before_s")
    kick = g.get("kick") or {}
    scorer = g.get("team")
    if g.get("own_goal") and kick.get("team") != scorer:
        origin = "own goal"
    elif restart.get("command") and since is not None and since <= SET_PIECE_GOAL_S:
        origin = str(restart["command"])
        if restart.get("team"):
            origin += " (own)" if restart["team"] == strategy_team else " (opponent)"
    else:
        origin = "open play"
    return {"time": g.get("time"), "for": scorer == strategy_team, "from": origin,
            "kick_x": kick.get("x"), "kick_y": kick.get("y")}


def shot_view(x: dict[str, Any], strategy_team: str) -> dict[str, Any]:
    """A shot of the simulator's log (`sim.stats`) from the strategy's view: ``for`` (taken by
    the strategy), its distance to the goal and its outcome."""
    return {"time": x.get("time"), "for": x.get("team") == strategy_team, "distance": x.get("distance"), "outcome": x.get("outcome")}


SHOT_BANDS = (3.0, 6.0, 9.0, 12.0)  # m from the goal centre: the distance bands of `shots_by_distance`


def _shot_bands(games: list[dict[str, Any]], taken: bool) -> dict[str, dict[str, int]]:
    """Shots and goals from them per distance band, e.g. {"3-6 m": {"shots": 9, "goals": 4}}."""
    out = {}
    lo = 0.0
    for hi in SHOT_BANDS:
        shots = [x for g in games for x in g.get("shot_log", []) if x["for"] == taken and x.get("distance") is not None and lo <= x["distance"] < hi]
        out[f"{lo:g}-{hi:g} m"] = {"shots": len(shots), "goals": sum(x.get("outcome") == "goal" for x in shots)}
        lo = hi
    return out


def _outcomes(games: list[dict[str, Any]], mine: bool) -> dict[str, int]:
    counts: Counter[str] = Counter()
    for g in games:
        counts.update(g.get("shot_outcomes", {}) if mine else g.get("opponent", {}).get("shot_outcomes", {}))
    return dict(sorted(counts.items()))


def totals(games: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(games)

    def total(k: str) -> int:
        return sum(int(g[k]) for g in games)

    tried, done = total("passes_tried"), total("passes_completed")
    return {
        "games": n,
        "mean_goal_difference": round(sum(g["goal_difference"] for g in games) / n, 4) if n else None,
        "wins": sum(g["result"] == "win" for g in games),
        "draws": sum(g["result"] == "draw" for g in games),
        "losses": sum(g["result"] == "loss" for g in games),
        "goals_for": total("goals_for"),
        "goals_against": total("goals_against"),
        "mean_possession": round(sum(g["possession"] for g in games) / n, 4) if n else None,
        "passes_tried": tried,
        "passes_completed": done,
        "pass_completion": round(done / tried, 4) if tried else None,
        "shots": total("shots"),
        "set_plays": total("set_plays"),
        "set_plays_executed": total("set_plays_executed"),
        "set_piece_offences": sum(int(g.get("set_piece_offences", 0)) for g in games),
        "opponent_set_piece_offences": sum(int(g["opponent"].get("set_piece_offences", 0)) for g in games),
        "opponent_passes_tried": sum(int(g["opponent"]["passes_tried"]) for g in games),
        "opponent_passes_completed": sum(int(g["opponent"]["passes_completed"]) for g in games),
        "opponent_shots": sum(int(g["opponent"]["shots"]) for g in games),
        "mean_territory": round(sum(g["territory"] for g in games) / n, 4) if n else None,
        "goals_from": {side: _origins(games, side == "for") for side in ("for", "against")},
        "shot_outcomes": {"for": _outcomes(games, True), "against": _outcomes(games, False)},
        "shots_by_distance": {"for": _shot_bands(games, True), "against": _shot_bands(games, False)},
    }


def _origins(games: list[dict[str, Any]], scored: bool) -> dict[str, int]:
    counts = Counter(goal["from"] for g in games for goal in g.get("goals", []) if goal["for"] == scored)
    return dict(sorted(counts.items()))


HEADER = f"{'game':>4} {'seed':>5} {'side':>6} {'score':>6} {'diff':>4} {'poss':>5} {'passes':>8} {'shots':>5} {'set plays':>9} {'wall s':>7} {'speed-up':>8}"


def table_row(g: dict[str, Any]) -> str:
    passes = f"{g['passes_completed']}/{g['passes_tried']}"
    sets = f"{g['set_plays_executed']}/{g['set_plays']}"
    speed = f"{g['speedup']}x" if g["speedup"] is not None else "-"
    wall = f"{g['wall_s']:.1f}" if g["wall_s"] is not None else "-"
    row = (f"{g['game']:>4} {g['seed']:>5} {g['strategy_team']:>6} {g['goals_for']:>3}:{g['goals_against']:<2} {g['goal_difference']:>+4} "
           f"{g['possession']:>5.2f} {passes:>8} {g['shots']:>5} {sets:>9} {wall:>7} {speed:>8}")
    return row + (f"  ERROR: {g['error']}" if g["error"] else "")


def run_tournament(base: TribotsConfig, a: argparse.Namespace) -> int:
    from robot_agent import components

    problem = check(a, components.names("behavior"))
    params: dict[str, Any] = {}
    if problem is None:
        try:
            params = strategy_params(a.strategy_params)
        except ValueError as e:
            problem = str(e)
    if problem:
        print(f"tribots tournament: {problem}", file=sys.stderr)
        return 2
    strategy, opponent = a.strategy, opponent_name(a.vs)
    root = Path(a.run_dir) if a.run_dir else Path(tempfile.mkdtemp(prefix="tribots-tournament-"))
    root.mkdir(parents=True, exist_ok=True)
    interrupted = False

    def on_signal(signum: int, _frame: Any) -> None:
        nonlocal interrupted
        interrupted = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    games: list[dict[str, Any]] = []
    reports: list[dict[str, Any]] = []
    t0 = time.monotonic()
    g = base.game
    _progress(f"{a.games} games of {g.duration_s:.0f} s, {g.team_size} vs {g.team_size}, lock-step: "
              f"{strategy} against {opponent}; logs in {root}")
    if not a.json:
        print(HEADER, flush=True)
    try:
        for i in range(a.games):
            if interrupted:
                break
            seed, side = a.seed + i, TEAMS[i % 2]
            _progress(f"game {i + 1}/{a.games}: seed {seed}, {strategy} plays {side}")
            report, error, where = play_game(lambda: game_config(base, seed, side, strategy, opponent, params),
                                             root / f"game-{i:02d}", lambda: interrupted)
            if interrupted:
                _progress(f"game {i + 1} interrupted; it does not count")
                break
            s = summarize(i, seed, side, report, error)
            s["run_dir"] = str(where)
            games.append(s)
            reports.append(report)
            _progress(f"game {i + 1}/{a.games}: {s['goals_for']}:{s['goals_against']} for {strategy} "
                      f"({s['wall_s']} s wall, {s['speedup']}x){' ERROR: ' + error if error else ''}")
            if not a.json:
                print(table_row(s), flush=True)
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
    ok = [s for s in games if not s["error"]]
    tot = totals(ok)
    result = {
        "strategy": strategy,
        "strategy_params": params,
        # what the strategy's team starts with: its behaviour's own parameters under those given
        "team_strategy": starting_parameters(strategy, params).model_dump(),
        "opponent": opponent,
        "games_requested": a.games,
        "seed": a.seed,
        "duration_s": g.duration_s,
        "team_size": g.team_size,
        "mode": "lockstep",
        "interrupted": interrupted,
        "failed_games": len(games) - len(ok),
        "wall_s": round(time.monotonic() - t0, 1),
        "mean_goal_difference": tot["mean_goal_difference"],
        "totals": tot,
        "games": games,
    }
    if a.report:
        Path(a.report).write_text(json.dumps({**result, "reports": reports}, indent=1))
    if a.json:
        print(json.dumps(result), flush=True)
    else:
        print(f"\n{strategy} against {opponent}: {tot['games']} games, mean goal difference {tot['mean_goal_difference']}, "
              f"{tot['wins']} won, {tot['draws']} drawn, {tot['losses']} lost ({tot['goals_for']}:{tot['goals_against']})")
        mp = tot["mean_possession"]
        mt = tot["mean_territory"]
        print(f"  possession {mp if mp is None else f'{mp:.2f}'}, territory {mt if mt is None else f'{mt:.2f}'}, passes completed {tot['passes_completed']}/{tot['passes_tried']}, "
              f"shots {tot['shots']}, set plays executed {tot['set_plays_executed']}/{tot['set_plays']}, "
              f"set pieces started by force with robots out of place {tot['set_piece_offences']} (opponent {tot['opponent_set_piece_offences']}); "
              f"{result['wall_s']} s wall", flush=True)
        for side, origins in tot["goals_from"].items():
            print(f"  goals {side}: " + (", ".join(f"{k} {v}" for k, v in origins.items()) or "none"), flush=True)
        for side, bands in tot["shots_by_distance"].items():
            print(f"  shots {side} (goals/shots): " + ", ".join(f"{k} {v['goals']}/{v['shots']}" for k, v in bands.items())
                  + "; " + (", ".join(f"{k} {v}" for k, v in tot["shot_outcomes"][side].items()) or "none"), flush=True)
    if interrupted:
        return 130
    return 1 if result["failed_games"] else 0
