"""The kernel's commands for Python: run, validate, plugins (advpr._advpr)."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Dict, List, Sequence, Union

if TYPE_CHECKING:  # for annotations only: pandas stays optional
    import pandas

    from ._advpr import LivePipeline, PluginInfo

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Union[str, Sequence[str]]

from .results import load_runs


def _kernel():
    from . import _advpr  # the compiled kernel; imported on first use so plugin files need not load it
    return _advpr


class Error(RuntimeError):
    """An advpr error (a bad manifest, a missing file, a plugin that failed): the message says where and how to fix it."""


def _overrides(overrides, keywords):
    if isinstance(overrides, str):
        overrides = [overrides]
    out = [str(o) for o in overrides or ()]
    for key, value in keywords.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, (list, tuple)):
            value = "[" + ",".join(str(v) for v in value) + "]"
        out.append(f"{key}={value}")
    return out


def _call(fn, *args):
    kernel = _kernel()
    try:
        return fn(kernel)(*args)
    except kernel.Error as e:
        raise Error(str(e)) from None


class Results:
    """The output folders of a run (one per sweep point) and their tables."""

    def __init__(self, folders: Sequence[PathLike]) -> None:
        self.folders = [os.fspath(f) for f in folders]

    @property
    def folder(self) -> str:
        return self.folders[0] if len(self.folders) == 1 else os.path.commonpath(self.folders)

    def table(self, name: str = "summary", as_rows: bool = False) -> "pandas.DataFrame | List[Dict[str, Any]]":
        return load_runs(self.folders, name, as_rows)

    summary = property(lambda self: self.table("summary"), doc="summary.csv of every run: a DataFrame")
    trials = property(lambda self: self.table("trials"), doc="trials.csv of every run: one row per trial x metric")
    evaluation = property(lambda self: self.table("evaluation"), doc="detector_evaluation.csv of every run")

    def __repr__(self) -> str:
        return f"advpr.Results({self.folder!r}, runs={len(self.folders)})"

    def _repr_html_(self) -> str:
        """In Jupyter: where the results are and each method's mean error per descriptor (and sweep point)."""
        import html
        head = f"<p><b>advpr.Results</b> {html.escape(self.folder)}: {len(self.folders)} run(s)</p>"
        try:
            s = self.summary
            errors = s[(s["metric"] == "mean_error") & (s["attack"] == "all")]
            index = [c for c in errors.columns if c not in ("kind", "seed", "dataset", "unit", "method", "metric",
                                                             "attack", "value")]
            table = errors.pivot_table(index=index, columns="method", values="value", observed=True)
            return head + f"<p>mean error ({html.escape(str(errors['unit'].iloc[0]))})</p>" + table.to_html(
                float_format=lambda v: f"{v:.2f}")
        except Exception as e:  # noqa: BLE001  (a folder without summary.csv still shows where it is)
            return head + f"<p>{html.escape(str(e))}</p>"


def run(manifest: PathLike, overrides: Overrides = (), *, force: bool = False, multirun: bool = False,
        progress: bool = True, **keywords: Any) -> Results:
    """Runs a manifest as `advpr run` does; `keywords` are overrides (trials=5,
    **{"scenario.zones": 4}). Returns its Results. Progress goes to stderr."""
    folders = _call(lambda k: k.run, os.fspath(manifest), _overrides(overrides, keywords), force, multirun, progress)
    return Results(folders)


def validate(manifest: PathLike, overrides: Overrides = (), *, multirun: bool = False, **keywords: Any) -> int:
    """Checks a manifest, its plugins, parameters and data; returns the number of runs it makes."""
    return _call(lambda k: k.validate, os.fspath(manifest), _overrides(overrides, keywords), multirun)


def plugins(kind: "str | None" = None, plugin_path: Sequence[PathLike] = ()) -> "pandas.DataFrame | List[PluginInfo]":
    """Every plugin on the plugin path (and `plugin_path`), as a DataFrame when
    pandas is there (else a list of dicts): kind, name, summary, library, params."""
    found = _call(lambda k: k.plugins, [os.fspath(p) for p in plugin_path])
    if kind is not None:
        found = [p for p in found if p["kind"] == kind]
    try:
        import pandas
    except ImportError:
        return found
    return pandas.DataFrame(found, columns=["kind", "name", "summary", "library", "params"])


def live(manifest: PathLike, overrides: Overrides = (), *, descriptor: str = "", method: str = "",
         **keywords: Any) -> "LivePipeline":
    """The live pipeline of one descriptor and one method of a paradigm manifest
    (docs/python.md, "Live pipeline"): pipeline.step(image, odometry) -> dict
    with reference, position, estimate, flagged, score, state, latency_ms, for
    a BGR (or grey) uint8 image as cv2 gives it; step_batch(frame, odometry)
    is the manifest's query frame as a run sees it."""
    return _call(lambda k: k.LivePipeline, os.fspath(manifest), _overrides(overrides, keywords), descriptor, method)
