"""The `tribots` command line: one sub-command per process kind, plus whole games and benchmarks.

    tribots game   [--team-size N] [--seed N] [--mode realtime|lockstep] [--headless]
                   [--duration S] [--report PATH] [--config FILE] [--loss P] [--delay-ms D] ...
                   [--refbox HOST:PORT]
    tribots tournament [--games N] [--seed S] [--strategy NAME] [--vs baseline|NAME]
                   [--duration S] [--team-size K] [--json] [--report PATH]
    tribots sim    [--config FILE] [--host H] [--port P] [--refbox-port P] [--mode ...] ...
    tribots coach  --team blue|yellow [--config FILE] [--port P] [--http-port P] [--viser-port P]
                   [--refbox HOST:PORT] [--no-sim] [--no-dashboard]
    tribots robot  --team blue|yellow --number K [--config FILE] [--coach HOST:PORT] [--sim HOST:PORT]
    tribots bench loop [--duration S] [--json]
    tribots bench vision|localization|ball|stuck|robustness [--seed N] [--json] ...
    tribots calibrate [--out FILE] [--seed N] [--images N]
    tribots plot localization-error|velocity [--out PNG] [--seed N]
    tribots plot goals --report REPORT [--out DIR] [--game G] [--seconds S]   (each goal's replay)
    tribots behaviors --tree [--replay] [--behavior NAME]   (the example tree, Figure 9/10, or
                   the tree of a registered behaviour component)
    tribots config       (print the default configuration as TOML)
"""

from __future__ import annotations

import argparse
import asyncio
import importlib
import json
import logging
import os
import signal
import sys
import time
from typing import Any

from shared.config import TribotsConfig, dump_toml, load


def _hostport(s: str) -> tuple[str, int]:
    host, sep, port = s.rpartition(":")
    if not sep or not port.isdigit():
        raise argparse.ArgumentTypeError(f"{s!r} is not HOST:PORT")
    return host or "127.0.0.1", int(port)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", help="TOML configuration file (see `tribots config`)")
    p.add_argument("--log-level", default=os.environ.get("TRIBOTS_LOG", "INFO"))


def _game_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--team-size", type=int)
    p.add_argument("--seed", type=int)
    p.add_argument("--mode", choices=("realtime", "lockstep"))
    p.add_argument("--duration", type=float, help="simulated seconds of play (0: until Ctrl-C)")
    p.add_argument("--half-length", type=float, help="seconds per half (default: 15 min, or half the duration)")


PIPELINES = {  # --pipeline: camera, vision and world model together
    "detections": ("detections", "detections", "simple"),
    "paper": ("omni", "omni", "tribots"),
}


def _component_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("robot components (by name, see robot_agent/components.py)")
    g.add_argument("--pipeline", choices=sorted(PIPELINES), help="detections: the fast sensor model and simple world model; "
                   "paper: rendered omnidirectional images, the image pipeline and the paper's world model")
    g.add_argument("--camera")
    g.add_argument("--vision")
    g.add_argument("--world-model")
    g.add_argument("--behavior")
    g.add_argument("--blue-behavior", help="blue's robots play this behaviour (overrides --behavior for blue)")
    g.add_argument("--yellow-behavior", help="yellow's robots play this behaviour")


def _impairment_flags(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("impairment of every coach-robot link")
    g.add_argument("--loss", type=float, help="loss probability 0..1")
    g.add_argument("--delay-ms", type=float)
    g.add_argument("--jitter-ms", type=float)
    g.add_argument("--duplicate", type=float)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="tribots", description="Brainstormers Tribots: robots, coach, simulator, dashboard")
    sub = ap.add_subparsers(dest="cmd", required=True)

    g = sub.add_parser("game", help="a whole game: simulator, two coaches, 2 x N robots")
    _common(g)
    _game_flags(g)
    _impairment_flags(g)
    _component_flags(g)
    g.add_argument("--headless", action="store_true", help="no dashboards")
    g.add_argument("--report", help="write the JSON report here")
    g.add_argument("--run-dir", help="where the processes' configuration, logs and statistics go")
    g.add_argument("--http-port", type=int, default=8001, help="blue's dashboard port (yellow: +1); 0: free ports")
    g.add_argument("--refbox", help="HOST:PORT of an external MSL RefBox for both coaches instead of the simulator's "
                   "referee (the game then runs in real time)")

    tn = sub.add_parser("tournament", help="N lock-step headless games of a strategy against the baseline, and their figures")
    _common(tn)
    from tribots.tournament import add_arguments as tournament_arguments

    tournament_arguments(tn)
    tn.add_argument("--pipeline", choices=sorted(PIPELINES), default="detections",
                    help="the robots' components (see tribots game --pipeline); default detections: a tournament compares "
                    "behaviours, and ten robots rendering images run lock-step games no faster than real time here")

    s = sub.add_parser("sim", help="the simulator and automatic referee")
    _common(s)
    _game_flags(s)
    s.add_argument("--host")
    s.add_argument("--port", type=int, help="UDP port for drivers and monitor subscriptions")
    s.add_argument("--refbox-port", type=int)
    s.add_argument("--no-referee", action="store_true", help="no automatic referee (use an external RefBox)")
    s.add_argument("--result", help="write the game's result JSON here at the end")

    c = sub.add_parser("coach", help="the coach server of one team")
    _common(c)
    _impairment_flags(c)
    c.add_argument("--team", required=True, choices=("blue", "yellow"))
    c.add_argument("--team-size", type=int)
    c.add_argument("--mode", choices=("realtime", "lockstep"))
    c.add_argument("--host", help="address to listen on for robots")
    c.add_argument("--port", type=int, help="UDP port for the robots")
    c.add_argument("--http-port", type=int)
    c.add_argument("--viser-port", type=int)
    c.add_argument("--refbox", help="HOST:PORT of the RefBox (default: the simulator's)")
    c.add_argument("--sim", type=_hostport, help="HOST:PORT of the simulator (for the truth stream)")
    c.add_argument("--no-sim", action="store_true", help="real robots: no simulator truth")
    c.add_argument("--no-dashboard", action="store_true")
    c.add_argument("--stats", help="write statistics JSON here at exit")

    r = sub.add_parser("robot", help="one robot's perception-action loop")
    _common(r)
    _impairment_flags(r)
    _component_flags(r)
    r.add_argument("--team", required=True, choices=("blue", "yellow"))
    r.add_argument("--number", required=True, type=int)
    r.add_argument("--mode", choices=("realtime", "lockstep"))
    r.add_argument("--seed", type=int)
    r.add_argument("--coach", type=_hostport, help="HOST:PORT of the team's coach")
    r.add_argument("--sim", type=_hostport, help="HOST:PORT of the simulator")
    r.add_argument("--stats", help="write statistics JSON here at exit")

    b = sub.add_parser("bench", help="benchmarks (JSON)")
    bsub = b.add_subparsers(dest="bench", required=True)
    bl = bsub.add_parser("loop", help="a 5-vs-5 game: loop timing, deadline misses, CPU and memory")
    bl.add_argument("--duration", type=float, default=60.0)
    bl.add_argument("--team-size", type=int, default=5)
    bl.add_argument("--seed", type=int, default=1)
    bl.add_argument("--json", action="store_true", help="print only the JSON")
    bl.add_argument("--lockstep-duration", type=float, default=None, help="simulated seconds of the lock-step run (default: --duration)")
    bl.add_argument("--no-lockstep", action="store_true", help="skip the lock-step speed measurement")
    bl.add_argument("--lockstep-runs", type=int, default=3, help="lock-step games to run (a shared machine's speed varies)")
    bl.add_argument("--config", help="TOML configuration (e.g. other camera, vision, world model components)")
    bl.add_argument("--pipeline", choices=sorted(PIPELINES), help="the robots' components (see tribots game --pipeline)")
    bl.add_argument("--behavior", help="the robots' behaviour by name (default: the configuration's, the paper's strategy "
                    "\"tribots\"; \"simple_play\" with --pipeline detections is the spine's game)")

    wanted = argv if argv is not None else sys.argv[1:]
    for name, (module, _, text) in BENCHES.items():
        sp = bsub.add_parser(name, help=text)
        if "bench" in wanted and name in wanted:  # import a benchmark only when it runs
            importlib.import_module(module).add_arguments(sp)
            if "--json" not in sp._option_string_actions:  # noqa: SLF001 - argparse has no public query
                sp.add_argument("--json", action="store_true", help="print only the JSON")

    c = sub.add_parser("calibrate", help="calibrate the mirror model from pictures of known markers")
    c.add_argument("--out", help="calibration file to write (default: the one the vision loads)")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--images", type=int, default=4)

    pl = sub.add_parser("plot", help="pictures of the paper's figures, and the goals of a game (PNG)")
    pl.add_argument("what", choices=sorted([*PLOTS, "goals"]))
    pl.add_argument("--out", help="PNG to write (default: <what>.png); goals: the directory (default: goals)")
    pl.add_argument("--seed", type=int, default=0)
    pl.add_argument("--report", help="goals: the report of `tribots game --report` or `tribots tournament --report`")
    pl.add_argument("--game", type=int, help="goals: only this game of a tournament report (from 0)")
    pl.add_argument("--seconds", type=float, help="goals: only the last seconds before each goal (default: all the replay holds, 8 s)")

    bh = sub.add_parser("behaviors", help="the behaviour framework (paper 5.1): trees and their course")
    bh.add_argument("--tree", action="store_true", help="print the tree (the Figure 9 attacker) as ASCII")
    bh.add_argument("--replay", action="store_true", help="step through the situations of Figure 10, printing the tree after each")
    bh.add_argument("--behavior", metavar="NAME", help="print the tree of this behaviour component (robot_agent/components.py) "
                    "instead of the example; it must be built on the framework (behavior_tree() not None)")

    sub.add_parser("config", help="print the default configuration as TOML")
    return ap


# benchmark name -> (module, function, help); each module has add_arguments(parser)
BENCHES = {
    "vision": ("bench.vision", "run_vision_bench", "omnidirectional camera and image pipeline against truth"),
    "localization": ("bench.localization", "run_localization_bench", "self-localization accuracy, speed and relocalization"),
    "ball": ("bench.ball", "run_ball_bench", "ball velocity after kicks, 3D ball with and without monocular observations"),
    "stuck": ("bench.stuck", "run_stuck_bench", "stuck detection on scripted pushes"),
    "robustness": ("bench.robustness", "run_robustness_bench", "one team's play over broken links: loss x delay sweep, an outage"),
    "drills": ("bench.drills", "run_drills_bench", "skills on the training ground: keeper against shots and rolling balls, finishing against a keeper"),
}
PLOTS = {
    "localization-error": ("bench.plot_localization", "plot_localization_error"),
    "velocity": ("bench.plot_velocity", "plot_velocity"),
}


def apply_flags(cfg: TribotsConfig, a: argparse.Namespace) -> TribotsConfig:
    """Command-line flags override the configuration file."""
    d = cfg.model_dump()
    g = d["game"]
    for flag, key in (("team_size", "team_size"), ("seed", "seed"), ("mode", "mode"), ("duration", "duration_s"), ("half_length", "half_length_s")):
        v = getattr(a, flag, None)
        if v is not None:
            g[key] = v
    rc = d["robot"]
    pipe = getattr(a, "pipeline", None)
    if pipe:
        rc["camera"], rc["vision"], rc["world_model"] = PIPELINES[pipe]
    for flag in ("camera", "vision", "world_model", "behavior"):
        v = getattr(a, flag, None)
        if v is not None:
            rc[flag] = v
    from robot_agent import components

    for kind in ("camera", "vision", "world_model", "behavior"):
        if rc[kind] not in components.names(kind):
            raise ValueError(f"robot.{kind}: no implementation named {rc[kind]!r}; known: {', '.join(components.names(kind))}")
    for team in ("blue", "yellow"):
        v = getattr(a, f"{team}_behavior", None)
        if v is not None and team in d["teams"]:
            d["teams"][team]["behavior"] = v
        chosen = d["teams"].get(team, {}).get("behavior")
        if chosen is not None and chosen not in components.names("behavior"):
            raise ValueError(f"teams.{team}.behavior: no implementation named {chosen!r}; known: {', '.join(components.names('behavior'))}")
    imp = d["impairment"]
    for flag, key in (("loss", "loss"), ("delay_ms", "delay_ms"), ("jitter_ms", "jitter_ms"), ("duplicate", "duplicate")):
        v = getattr(a, flag, None)
        if v is not None:
            imp[key] = v
    return TribotsConfig.model_validate(d)


def _setup_logging(level: str, name: str) -> None:
    logging.basicConfig(
        level=getattr(logging, str(level).upper(), logging.INFO),
        format=f"%(asctime)s {name} %(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )


def run_async(coro: Any) -> Any:
    """Run a process's main coroutine on uvloop where it exists (about five times less event-loop
    CPU per datagram than asyncio's default loop, measured here), else on asyncio's loop."""
    try:
        import uvloop
    except ImportError:  # pragma: no cover - e.g. Windows
        return asyncio.run(coro)
    return uvloop.run(coro)


def _die_with_parent() -> None:
    """Processes started by `tribots game` end when it ends, even if it is killed (Linux)."""
    if os.environ.get("TRIBOTS_PDEATHSIG") != "1" or not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        if os.getppid() == 1:
            os.kill(os.getpid(), signal.SIGTERM)
    except OSError:  # pragma: no cover
        pass


def main(argv: list[str] | None = None) -> int:
    prof_dir = os.environ.get("TRIBOTS_PROFILE_DIR")
    if prof_dir:  # developers: a cProfile dump of each process, for finding where time goes
        import atexit
        import cProfile

        prof = cProfile.Profile(time.process_time)
        name = "-".join(a for a in (argv or sys.argv[1:]) if not a.startswith("-") and "/" not in a)[:60]
        atexit.register(lambda: prof.dump_stats(os.path.join(prof_dir, f"{name}-{os.getpid()}.prof")))
        prof.enable()
    return _main(argv)


def _print_component_tree(name: str, replay: bool = False) -> int:
    """`tribots behaviors --tree --behavior NAME`: the tree of a registered behaviour component,
    as robot 2 of blue would build it (without marks: it has not run)."""
    from robot_agent import components

    if replay:
        print("tribots behaviors: --replay replays the Figure 10 course of the example tree; "
              "it has no situations for --behavior", file=sys.stderr)
        return 2
    if name not in components.names("behavior"):
        print(f"tribots behaviors: no behaviour component named {name!r}; known: "
              f"{', '.join(components.names('behavior'))}", file=sys.stderr)
        return 2
    component = components.create("behavior", name, team="blue", number=2)
    tree = component.behavior_tree()
    if tree is None:
        print(f"tribots behaviors: the behaviour {name!r} has no behaviour tree (its behavior_tree() is None: "
              "it is not built on the framework of robot_agent.behavior.framework)", file=sys.stderr)
        return 1
    print(tree.render(legend=True))
    return 0


def _main(argv: list[str] | None = None) -> int:
    a = build_parser(argv).parse_args(argv)
    if a.cmd == "config":
        print(dump_toml(TribotsConfig()))
        return 0
    if a.cmd == "bench":
        if a.bench == "loop":
            from bench.loop import run_loop_bench
            from robot_agent import components

            if a.behavior is not None and a.behavior not in components.names("behavior"):
                print(f"tribots bench loop: no behaviour named {a.behavior!r}; known: {', '.join(components.names('behavior'))}", file=sys.stderr)
                return 2
            result = run_loop_bench(a)
        else:
            module, fn, _ = BENCHES[a.bench]
            result = getattr(importlib.import_module(module), fn)(a)
        print(json.dumps(result, indent=None if getattr(a, "json", False) else 1))
        return 0
    if a.cmd == "behaviors":
        from robot_agent.behavior.examples.attacker import figure10_course, make_attacker_strategy
        from robot_agent.behavior.framework import BehaviorTree

        if a.behavior is not None:
            return _print_component_tree(a.behavior, replay=a.replay)
        tree = BehaviorTree(make_attacker_strategy(), debug=True)
        if not a.replay:
            print(tree.render(legend=True))
            return 0
        for label, situation in figure10_course():
            tree.step(situation)
            print(f"== {label}: {tree.last_record.summary() if tree.last_record else ''}")
            print(tree.render(legend=False))
        return 0
    if a.cmd == "calibrate":
        from robot_agent.vision.calibration import run_calibration

        try:
            report = run_calibration(a.out, seed=a.seed, images=a.images)
        except ValueError as e:
            print(f"tribots calibrate: {e}", file=sys.stderr)
            return 1
        print(json.dumps(report, indent=1))
        return 0
    if a.cmd == "plot" and a.what == "goals":
        from tribots.replay import plot_goals

        if not a.report:
            print("tribots plot goals: --report REPORT is needed (a game's or a tournament's report)", file=sys.stderr)
            return 2
        try:
            print(json.dumps(plot_goals(a.report, a.out or "goals", game=a.game, seconds=a.seconds), indent=1))
        except ValueError as e:
            print(f"tribots plot goals: {e}", file=sys.stderr)
            return 2
        return 0
    if a.cmd == "plot":
        module, fn = PLOTS[a.what]
        out = a.out or f"{a.what}.png"
        print(json.dumps(getattr(importlib.import_module(module), fn)(out, seed=a.seed), indent=1, default=str))
        return 0
    try:
        cfg = apply_flags(load(a.config), a)
    except (OSError, ValueError) as e:
        print(f"tribots: bad configuration: {e}", file=sys.stderr)
        return 2
    if a.cmd == "tournament":
        _setup_logging(a.log_level, "tournament")
        from tribots.tournament import run_tournament

        return run_tournament(cfg, a)
    if a.cmd == "game":
        _setup_logging(a.log_level, "game")
        from tribots.game import run_game

        if a.refbox:
            d = cfg.model_dump()
            host, _, port = a.refbox.rpartition(":")
            if not host or not port.isdigit():
                print(f"tribots game: --refbox wants HOST:PORT, got {a.refbox!r}", file=sys.stderr)
                return 2
            for t in d["teams"].values():
                t["refbox"] = a.refbox
            d["sim"]["auto_referee"] = False
            if d["game"]["mode"] != "realtime":
                print("tribots game: with an external RefBox the game runs in real time", file=sys.stderr)
            d["game"]["mode"] = "realtime"
            cfg = TribotsConfig.model_validate(d)
        return run_game(cfg, a)
    _die_with_parent()
    if a.cmd == "sim":
        _setup_logging(a.log_level, "sim")
        d = cfg.model_dump()
        for flag, key in (("host", "host"), ("port", "port"), ("refbox_port", "refbox_port")):
            if getattr(a, flag) is not None:
                d["sim"][key] = getattr(a, flag)
        if a.no_referee:
            d["sim"]["auto_referee"] = False
        cfg = TribotsConfig.model_validate(d)
        from sim.server import main_async

        result = run_async(main_async(cfg, a.result))
        logging.getLogger("tribots").info("game over: %s", result["score"])
        return 0
    if a.cmd == "coach":
        _setup_logging(a.log_level, f"coach-{a.team}")
        d = cfg.model_dump()
        t = d["teams"][a.team]
        for flag, key in (("host", "coach_host"), ("port", "coach_port"), ("http_port", "http_port"), ("viser_port", "viser_port"), ("refbox", "refbox")):
            if getattr(a, flag) is not None:
                t[key] = getattr(a, flag)
        if a.team_size is not None:
            d["game"]["team_size"] = a.team_size
        if a.mode is not None:
            d["game"]["mode"] = a.mode
        if a.sim is not None:
            d["sim"]["host"], d["sim"]["port"] = a.sim
        if a.no_dashboard:
            d["coach"]["viser"] = False
        cfg = TribotsConfig.model_validate(d)
        from coach_server.server import main_async as coach_main

        coach_main_kw: dict[str, Any] = {"use_sim": not a.no_sim, "dashboard": not a.no_dashboard}
        run_async(coach_main(cfg, a.team, a.stats, **coach_main_kw))
        return 0
    if a.cmd == "robot":
        _setup_logging(a.log_level, f"robot-{a.team}-{a.number}")
        d = cfg.model_dump()
        if a.coach is not None:
            d["teams"][a.team]["coach_host"], d["teams"][a.team]["coach_port"] = a.coach
        if a.sim is not None:
            d["sim"]["host"], d["sim"]["port"] = a.sim
        if a.mode is not None:
            d["game"]["mode"] = a.mode
        cfg = TribotsConfig.model_validate(d)
        from robot_agent.loop import main_async as robot_main

        run_async(robot_main(cfg, a.team, a.number, a.stats))
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
