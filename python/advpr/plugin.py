"""Plugins written in Python: a class in a .py file on the plugin path,
registered by one of the decorators below (docs/python.md).

    import advpr

    @advpr.detector("py-threshold", summary="flags a far best match",
                    params=[advpr.param("threshold", 0.5, min=0.0, doc="flag above this distance")])
    class Threshold:
        def __init__(self, threshold):
            self.threshold = threshold
        def detect(self, step):
            return step.best_distance > self.threshold, float(step.best_distance)

advpr reads the parameters declared here like a C++ plugin's: `advpr plugins`
lists them, manifests are checked against them (type, range, choices, "did
you mean"), and the class is built with them as keyword arguments. Arrays
advpr hands a method (descriptors, distance rows, images) are NumPy views of
its own buffers, read-only unless the method is meant to write them (an
attack's query, a feature defence's row), valid for that call only: keep a
copy (numpy.array(view)) of what you need later. Randomness comes from
`seed` (numpy.random.default_rng(seed)), never from global state, so runs are
reproducible for any thread count.
"""
from __future__ import annotations

import importlib.util
from typing import Any, Callable, Dict, Iterable, Optional, Sequence, TypeVar
import math
import os
import sys
import traceback
import zlib

C = TypeVar("C", bound=type)  # the decorated class, returned as it is
KINDS = ("detector", "attack", "defence", "matcher", "navigator")
_registered = []  # filled while a plugin file is imported


def param(name: str, default: "bool | int | float | str", *, min: Optional[float] = None,
          max: Optional[float] = None, choices: Iterable[str] = (), doc: str = "", path: bool = False) -> Dict[str, Any]:
    """A parameter: its type is the default's (bool, int, float or str)."""
    if isinstance(default, bool):
        kind = "bool"
    elif isinstance(default, int):
        kind = "int"
    elif isinstance(default, float):
        kind = "double"
    elif isinstance(default, str):
        kind = "string"
    else:
        raise TypeError(f"parameter {name!r}: the default must be a bool, int, float or str, not {type(default).__name__}")
    if path and kind != "string":
        raise TypeError(f"parameter {name!r}: a path parameter has a str default")
    if choices and kind != "string":
        raise TypeError(f"parameter {name!r}: choices are for str parameters")
    for bound in (min, max):
        if bound is not None and (kind in ("bool", "string") or not math.isfinite(float(bound))):
            raise TypeError(f"parameter {name!r}: min and max are finite numbers, for int and float parameters")
    return {"name": name, "type": kind, "default": default, "min": min, "max": max,
            "choices": [str(c) for c in choices], "doc": doc, "path": bool(path)}


def _register(kind, name, summary, params, extra):
    def wrap(cls):
        if not isinstance(cls, type):
            raise TypeError(f"@advpr.{kind}({name!r}) decorates a class, not {cls!r}")
        for p in params:
            if not isinstance(p, dict) or "type" not in p:
                raise TypeError(f"@advpr.{kind}({name!r}): params are made with advpr.param(...), not {p!r}")
        source = os.path.abspath(sys.modules[cls.__module__].__file__)
        _registered.append(dict(extra, kind=kind, name=name, summary=summary or (cls.__doc__ or "").strip().split("\n")[0],
                                params=list(params), cls=cls, file=source,
                                line=cls.__init__.__code__.co_firstlineno
                                if hasattr(cls.__init__, "__code__") else 1))
        return cls
    if not isinstance(name, str) or not name or any(c.isspace() for c in name):
        raise ValueError(f"@advpr.{kind}: the name is a non-empty string without spaces, not {name!r}")
    return wrap


def detector(name: str, *, summary: str = "", params: Sequence[Dict[str, Any]] = ()) -> Callable[[C], C]:
    """A detector: detect(step) -> (flagged, score); optional fit(setup), reset().

    Class attributes: needs_distances (True), needs_images (False),
    uses_ground_truth (False: only a simulated detector may set it)."""
    return _register("detector", name, summary, params, {})


def attack(name: str, *, space: str, summary: str = "", params: Sequence[Dict[str, Any]] = ()) -> Callable[[C], C]:
    """An attack: space "feature" (attack_features(q, ctx) -> locations, q written
    in place) or "image" (attack_image(image, ctx) -> pixel indices row*cols+col,
    image written in place). Class attribute uses_ground_truth (False)."""
    if space not in ("feature", "image"):
        raise ValueError(f"@advpr.attack({name!r}): space is 'feature' or 'image', not {space!r}")
    return _register("attack", name, summary, params, {"space": space})


def defence(name: str, *, space: str, applies_to_reference: bool, random: bool = False, summary: str = "",
            params: Sequence[Dict[str, Any]] = ()) -> Callable[[C], C]:
    """A defence: space "feature" (transform_features(row, seed) in place; optional
    fit(reference)) or "image" (transform_image(image, seed) -> new image of the
    same shape and dtype)."""
    if space not in ("feature", "image"):
        raise ValueError(f"@advpr.defence({name!r}): space is 'feature' or 'image', not {space!r}")
    return _register("defence", name, summary, params,
                     {"space": space, "applies_to_reference": bool(applies_to_reference), "random": bool(random)})


def matcher(name: str, *, summary: str = "", params: Sequence[Dict[str, Any]] = ()) -> Callable[[C], C]:
    """A place matcher: observe(obs) -> (reference, score, second_score); optional
    fit(setup), reset(). Class attribute needs_distances (True)."""
    return _register("matcher", name, summary, params, {})


def navigator(name: str, *, summary: str = "", params: Sequence[Dict[str, Any]] = ()) -> Callable[[C], C]:
    """A navigator: reset(setup), decide(obs) -> state index."""
    return _register("navigator", name, summary, params, {})


class Step:
    """What a detector sees at one step (the C++ DetectionInput)."""
    __slots__ = ("step", "query", "distances", "matched_reference", "matched_position", "best_distance",
                 "second_distance", "previous_estimate", "odometry", "state", "advance", "image", "attacked",
                 "match_correct", "seed")

    def __init__(self, *values):
        for slot, value in zip(self.__slots__, values):
            setattr(self, slot, value)


class Context:
    """Attributes given by keyword; a callable passed as `lazy_<name>` is called
    on first access of <name> (lists of images are built only when read)."""

    def __init__(self, **values):
        self.__dict__.update(values)

    def __getattr__(self, name):
        build = self.__dict__.get("lazy_" + name)
        if build is None:
            raise AttributeError(name)
        value = build()
        self.__dict__[name] = value
        return value


_helpers = {}  # plugin folder -> {module name: module} of the helpers its files imported


def _folder_of(module):
    file = getattr(module, "__file__", None)
    return os.path.dirname(os.path.abspath(file)) if file else None


def _load(path):
    """Imports one plugin file; returns what it registered.

    Each plugin folder is its own namespace: while a file loads, only its own
    folder is searched for helpers (`import _common` finds this folder's
    _common.py, never another plugin folder's), and the helpers other folders'
    files imported are set aside, so two folders may each have a _common.py.
    Import helpers at the top of the file: that is when the folder is set up."""
    path = os.path.abspath(path)
    folder = os.path.dirname(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    tag = format(zlib.crc32(folder.encode()), "08x")  # one module per file, whichever folder it is in
    module_name = "advpr_plugin_" + "".join(c if c.isalnum() else "_" for c in stem) + "_" + tag
    others = [f for f in _helpers if f != folder]
    for f in others:  # other folders' helpers out of the way
        for name in _helpers[f]:
            sys.modules.pop(name, None)
    sys.modules.update(_helpers.get(folder, {}))
    saved_path = list(sys.path)
    sys.path[:] = [folder] + [p for p in sys.path if p != folder and p not in others]
    before = set(sys.modules)
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    start = len(_registered)
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[module_name]
        del _registered[start:]
        raise
    finally:
        sys.path[:] = [folder] + [p for p in saved_path if p != folder]
    mine = _helpers.setdefault(folder, {})
    for name in set(sys.modules) - before - {module_name}:
        if _folder_of(sys.modules[name]) == folder:
            mine[name] = sys.modules[name]
    found = _registered[start:]
    del _registered[start:]
    return [r for r in found if r["file"] == path] or found


def _guard_process():
    """In advpr's own interpreter: os._exit in a plugin raises instead of ending
    advpr without a word (a process the plugin forked still ends with it)."""
    pid = os.getpid()
    real_exit = os._exit

    def _exit(status):
        if os.getpid() == pid:
            raise SystemExit(f"os._exit({status}) was called in a plugin: a plugin may not end advpr "
                             "(raise an exception to fail the run)")
        real_exit(status)
    os._exit = _exit


def _where(exc, plugin_file, cls=None, method=None, tb=None):
    """(file, line, text) of an exception: the innermost frame in the plugin's
    file (else the innermost frame; else, raised where advpr called it, the
    method's definition), and the whole traceback."""
    tb = tb if tb is not None else exc.__traceback__
    frames = traceback.extract_tb(tb)
    mine = [f for f in frames if os.path.abspath(f.filename) == plugin_file]
    frame = (mine or frames or [None])[-1]
    text = "".join(traceback.format_exception(type(exc), exc, tb)).rstrip()
    if frame is not None:
        return frame.filename, frame.lineno, text
    file, line = _method_line(cls, method) if cls is not None and method else ("", 0)
    return file or plugin_file, line, text


def _method_line(cls, method):
    """Where a method is defined: for messages about what it returned."""
    fn = getattr(cls, method, None)
    code = getattr(fn, "__code__", None)
    if code is None:
        return "", 0
    return code.co_filename, code.co_firstlineno
