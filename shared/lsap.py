"""scipy's `linear_sum_assignment` (the optimal assignment, Jonker-Volgenant), without importing
the rest of `scipy.optimize`.

`from scipy.optimize import linear_sum_assignment` runs the whole package's import: some 600
modules and 28 MB of private memory per process, for one compiled function. Every robot process
(its obstacle tracker associates sightings with tracks every frame) would pay that; ten robots,
a quarter of a gigabyte. So the compiled module that scipy.optimize itself re-exports
(`scipy/optimize/_lsap*.so`) is loaded on its own, and if that ever fails (another scipy
layout), the public import is used: the function is the same either way.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import logging
from pathlib import Path
from typing import Any, Callable

log = logging.getLogger(__name__)


def _load() -> Callable[..., Any]:
    try:
        import scipy

        base = Path(scipy.__path__[0]) / "optimize"
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            path = base / f"_lsap{suffix}"
            if path.exists():
                name = "scipy.optimize._lsap"
                loader = importlib.machinery.ExtensionFileLoader(name, str(path))
                spec = importlib.util.spec_from_file_location(name, str(path), loader=loader)
                if spec is None:
                    break
                module = importlib.util.module_from_spec(spec)
                loader.exec_module(module)
                return module.linear_sum_assignment
    except Exception as e:  # pragma: no cover - another scipy layout
        log.debug("scipy's _lsap not loadable on its own (%s): importing scipy.optimize", e)
    from scipy.optimize import linear_sum_assignment as lsa

    return lsa


linear_sum_assignment = _load()
