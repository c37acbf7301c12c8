"""User assignment methods, registered through the entry-point group ``polyform.methods``.

A method is a callable ``method(cost) -> goal_of``: ``cost`` is the cost matrix (followers
x vertices, a float numpy array, ``cost[i, g]`` the distance from follower i+1 to vertex
g, from the leader's estimates); ``goal_of[i]`` is follower i+1's vertex index. A package
registers one in its pyproject.toml::

    [project.entry-points."polyform.methods"]
    far-first = "my_package.methods:far_first"

and, once installed, ``far-first`` is a method like the built-in ones: ``polyform run
--method far-first``, ``polyform experiment --method least-power,far-first``, the app's
method list. `register_method` adds one in-process (a notebook).

A method's errors are reported, not fatal: an exception it raises (``SystemExit`` too: a
method that calls ``sys.exit``), or an answer that is not a permutation of the vertices,
becomes one `PluginError` naming the method (the CLI prints it as one line, a sweep
records it in the trial's ``failure`` column, the app shows it).

Plugins are imported lazily: a plugin's module is imported only when its method is named
(`is_plugin`, `plugin_assign`) or the methods are listed (`method_names`, `methods`), never
for a built-in method. One that cannot be imported (it raises, or exits, on import) is
one warning line, left out of the lists (`load_errors` says why), and the built-in
methods and the other plugins work as before.
"""

from __future__ import annotations

import logging
import re
from collections.abc import Callable
from importlib import metadata
from typing import TYPE_CHECKING, Any

import numpy as np

from .choices import METHODS
from .errors import PluginError

if TYPE_CHECKING:  # scipy loads with it: validating a scenario need not wait for it
    from .assignment import Assignment

GROUP = "polyform.methods"

log = logging.getLogger("polyform.plugins")

Method = Callable[[np.ndarray], Any]

_BUILTIN = METHODS
_registered: dict[str, Method] = {}
_points: dict[str, metadata.EntryPoint] | None = None  # installed plugins, not imported
_loaded: dict[str, Method | None] = {}  # imported so far (None: could not be)
load_errors: dict[str, str] = {}


def _entry_points() -> dict[str, metadata.EntryPoint]:
    """The installed plugin methods by name, listed (cheap) but not imported."""
    global _points
    if _points is None:
        _points = {}
        for ep in metadata.entry_points(group=GROUP):
            if ep.name in _BUILTIN:
                if ep.name not in load_errors:
                    load_errors[ep.name] = "the name of a built-in method"
                    log.warning(
                        "plugin method %r ignored: a built-in method has that name", ep.name
                    )
                continue
            _points.setdefault(ep.name, ep)
    return _points


def _load(name: str) -> Method | None:
    """Plugin ``name``'s callable, imported on first use; None if it cannot be."""
    if name in _loaded:
        return _loaded[name]
    ep = _entry_points().get(name)
    if ep is None:
        return None
    func: Any = None
    try:
        func = ep.load()
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - someone else's package
        why = f"exits on import ({exc.code!r})" if isinstance(exc, SystemExit) else None
        load_errors[name] = why or f"{type(exc).__name__}: {exc}"
        log.warning("plugin method %r (%s) cannot be loaded: %s", name, ep.value, load_errors[name])
        func = None
    else:
        if not callable(func):
            load_errors[name] = f"{ep.value} is not callable"
            log.warning("plugin method %r: %s is not callable", name, ep.value)
            func = None
    _loaded[name] = func
    out: Method | None = func
    return out


def _plugin(name: str) -> Method | None:
    if name in _BUILTIN:
        return None
    return _registered.get(name) or _load(name)


def methods() -> dict[str, Method]:
    """Every plugin method by name (each imported): installed entry points, then
    `register_method` ones."""
    found = {name: _load(name) for name in _entry_points()}
    return {**{k: f for k, f in found.items() if f is not None}, **_registered}


def method_names() -> tuple[str, ...]:
    """The built-in methods, then the plugins' in name order (those that load)."""
    return (*_BUILTIN, *sorted(methods()))


def listed_names() -> tuple[str, ...]:
    """The built-in methods, then every installed or registered plugin's name, none of
    them imported (for help texts; one that cannot load is still listed)."""
    return (*_BUILTIN, *sorted(set(_entry_points()) | set(_registered)))


def is_plugin(name: str) -> bool:
    """Whether ``name`` is a plugin method that loads (only that plugin is imported)."""
    return _plugin(name) is not None


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


def register_method(name: str, func: Method) -> None:
    """Add a method in this process (as an entry point would); replaces one of that name.
    The name is a word of letters, digits, ``_``, ``.`` and ``-`` beginning with a letter
    or digit: it is a CSV cell and an item of ``--method a,b``."""
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise PluginError(
            f"method: {name!r} is not a method name (letters, digits, _ . -, beginning "
            "with a letter or digit)"
        )
    if name in _BUILTIN:
        raise ValueError(f"method: {name!r} is a built-in method")
    if not callable(func):
        raise TypeError(f"method {name!r}: {func!r} is not callable")
    _registered[name] = func


def unregister_method(name: str) -> None:
    """Remove a method added by `register_method`; an unknown name is ignored."""
    _registered.pop(name, None)


def reload() -> None:
    """Look for installed plugins again (after installing one in a running process)."""
    global _points
    _points = None
    _loaded.clear()
    load_errors.clear()


def check_permutation(name: str, answer: Any, n: int) -> np.ndarray:
    """``answer`` as an int array if it gives each of n followers its own vertex 0..n-1."""
    try:
        goal_of = np.asarray(answer)
    except Exception as exc:  # noqa: BLE001 - whatever the plugin returned
        raise PluginError(f"method {name}: cannot read its answer ({exc})") from None
    if goal_of.shape != (n,):
        raise PluginError(
            f"method {name}: returned shape {goal_of.shape}, expected one vertex for each "
            f"of {n} followers"
        )
    if goal_of.dtype.kind not in "iu":
        if goal_of.dtype.kind != "f" or not np.all(np.isfinite(goal_of)):
            raise PluginError(f"method {name}: returned non-integer vertices {goal_of.tolist()}")
        if not np.all(goal_of == np.round(goal_of)):
            raise PluginError(f"method {name}: returned non-integer vertices {goal_of.tolist()}")
    goal_of = goal_of.astype(np.int64)
    if sorted(goal_of.tolist()) != list(range(n)):
        raise PluginError(
            f"method {name}: returned {goal_of.tolist()}, not a permutation of 0..{n - 1}"
        )
    return goal_of


def plugin_assign(name: str, cost: np.ndarray) -> Assignment:
    """Run plugin ``name`` on the cost matrix; its assignment with the sum and max cost."""
    func = _plugin(name)
    if func is None:
        why = load_errors.get(name)
        raise PluginError(
            f"method {name}: cannot be loaded ({why})"
            if why
            else f"method {name}: no such plugin method"
        )
    c = np.array(cost, dtype=float)  # the plugin's own copy
    try:
        answer = func(c)
    except SystemExit as exc:  # sys.exit() in a method ends the method, not the program
        raise PluginError(f"method {name} failed: it called sys.exit({exc.code!r})") from None
    except Exception as exc:  # noqa: BLE001 - reported, not fatal
        raise PluginError(f"method {name} failed: {type(exc).__name__}: {exc}") from None
    goal_of = check_permutation(name, answer, cost.shape[0])
    from .assignment import Assignment

    picked = np.asarray(cost, dtype=float)[np.arange(len(goal_of)), goal_of]
    return Assignment(
        goal_of=goal_of,
        sum_cost=float(picked.sum()),
        max_cost=float(picked.max()) if len(picked) else 0.0,
        objective="",
        method=name,
        candidates_evaluated=0,
    )
