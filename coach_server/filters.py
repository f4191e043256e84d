"""Untyped messages through the coach: a chain of filters (paper 3.2: the coach "interprets"
messages; the design of pipes and filters). Every untyped message, from a robot or from the REST
API, passes the filters in order before the coach routes it; each filter may

- forward it unchanged (return it),
- rewrite it (return another `TextMsg`: new text, new addressee),
- forward several (return a list),
- interpret it itself and drop it (return None), or keep it and act on it as well.

A filter is any callable `(msg: TextMsg, coach) -> TextMsg | list[TextMsg] | None`; name one in
the configuration (`coach.message_filters`, "module:attribute", a callable or a class built with
no arguments) to plug it in. A filter that raises is logged with the message and skipped (the
message goes on as it was): a plug-in's bug must not silence the team.

The shipped filters:

- `SenderRate` drops a robot's messages beyond `per_s` a second (a runaway behaviour cannot
  flood its team-mates); dropped ones are counted.
- `CoachCommands` interprets messages addressed to the coach that ask it for something:
  `strategy NAME=VALUE ...` changes strategy parameters (validated like the REST API's; refused
  ones are answered with the reason), anything else addressed to the coach is only recorded.
"""

from __future__ import annotations

import importlib
import logging
from collections import defaultdict, deque
from typing import TYPE_CHECKING, Any, Callable

from pydantic import ValidationError

from shared.messages import TextMsg

if TYPE_CHECKING:  # pragma: no cover
    from coach_server.server import CoachServer

log = logging.getLogger(__name__)

Filter = Callable[[TextMsg, "CoachServer"], "TextMsg | list[TextMsg] | None"]


class SenderRate:
    def __init__(self, per_s: float = 10.0) -> None:
        self.per_s = per_s
        self.sent: dict[int, deque[float]] = defaultdict(deque)
        self.dropped = 0

    def __call__(self, msg: TextMsg, coach: "CoachServer") -> TextMsg | None:
        if msg.sender == 0:  # the coach's own (REST) messages are not limited
            return msg
        now = coach.clock()
        times = self.sent[msg.sender]
        while times and now - times[0] > 1.0:
            times.popleft()
        if len(times) >= self.per_s:
            self.dropped += 1
            return None
        times.append(now)
        return msg


class CoachCommands:
    def __init__(self) -> None:
        self.applied = 0
        self.refused = 0

    def __call__(self, msg: TextMsg, coach: "CoachServer") -> TextMsg | list[TextMsg] | None:
        if msg.to != "coach" or not msg.text.startswith("strategy "):
            return msg
        values: dict[str, Any] = {}
        for item in msg.text.split()[1:]:
            name, _, raw = item.partition("=")
            values[name] = _value(raw)
        try:
            coach.set_strategy(values, f"robot {msg.sender}" if msg.sender else "coach message")
            self.applied += 1
            return msg  # recorded as well
        except ValidationError as e:
            self.refused += 1
            why = "; ".join(f"{'.'.join(str(x) for x in err['loc'])}: {err['msg']}" for err in e.errors())
            return [msg, TextMsg(sender=0, to=msg.sender, text=f"refused: {why}"[:512])] if msg.sender else msg


def _value(raw: str) -> Any:
    for conv in (int, float):
        try:
            return conv(raw)
        except ValueError:
            pass
    return raw


def load_filter(target: str) -> Filter:
    """A filter named "module:attribute": a callable, or a class built with no arguments."""
    module, _, attr = target.partition(":")
    if not module or not attr:
        raise ValueError(f"message filter {target!r}: expected 'module:attribute'")
    obj = getattr(importlib.import_module(module), attr)
    return obj() if isinstance(obj, type) else obj


class FilterChain:
    def __init__(self, filters: list[Filter]) -> None:
        self.filters = filters
        self.passed = 0
        self.dropped = 0
        self.errors = 0

    def __call__(self, msg: TextMsg, coach: "CoachServer") -> list[TextMsg]:
        msgs = [msg]
        for f in self.filters:
            out: list[TextMsg] = []
            for m in msgs:
                try:
                    got = f(m, coach)
                except Exception:
                    self.errors += 1
                    log.exception("message filter %r failed on %r from %d; the message goes on", f, m.text[:80], m.sender)
                    got = m
                if got is None:
                    continue
                out.extend(got if isinstance(got, list) else [got])
            msgs = out
        if msgs:
            self.passed += 1
        else:
            self.dropped += 1
        return msgs
