"""Choosing a component's implementation by name (paper 3.1: "alternative implementations for
each component can be plugged into the software framework easily without changing the existing
code"), as the original Tribots chose theirs from a configuration file through a factory.

Entries name "module:Class" so that an implementation's module is imported only when chosen.
Register another implementation with `register(kind, name, "package.module:Class")`.
"""

from __future__ import annotations

import importlib
from typing import Any

REGISTRY: dict[str, dict[str, str]] = {
    "camera": {
        "detections": "robot_agent.drivers.camera_model:DetectionCamera",
        "omni": "robot_agent.drivers.omni_camera:OmniCamera",
    },
    "vision": {
        "detections": "robot_agent.vision.detections:DetectionVision",
        "omni": "robot_agent.vision.omni:OmniVision",
    },
    "world_model": {
        "simple": "robot_agent.world_model.simple:SimpleWorldModel",
        "tribots": "robot_agent.world_model.tribots:TribotsWorldModel",
    },
    "behavior": {
        "simple_play": "robot_agent.behavior.simple_play:SimplePlay",
        "tribots": "robot_agent.behavior.strategy:TribotsStrategy",
    },
}


def register(kind: str, name: str, target: str) -> None:
    REGISTRY.setdefault(kind, {})[name] = target


def names(kind: str) -> list[str]:
    return sorted(REGISTRY.get(kind, {}))


def resolve(kind: str, name: str) -> type:
    try:
        target = REGISTRY[kind][name]
    except KeyError:
        raise KeyError(f"no {kind} implementation named {name!r}; known: {', '.join(names(kind)) or 'none'}") from None
    module, _, cls = target.partition(":")
    return getattr(importlib.import_module(module), cls)


def create(kind: str, name: str, **kwargs: Any) -> Any:
    return resolve(kind, name)(**kwargs)
