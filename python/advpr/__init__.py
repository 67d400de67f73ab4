"""advpr from Python (docs/python.md).

    import advpr
    results = advpr.run("experiments/default.yaml", trials=5)  # overrides as keywords or "k=v" strings
    results.summary                                           # pandas.DataFrame, the manifest's order kept
    advpr.validate("experiments/table2-corridor.yaml")
    advpr.plugins()                                          # every plugin on the plugin path
    advpr.load("results/table2-corridor", table="trials")   # a results folder or a sweep's
    advpr.wide(advpr.load("results/table2-corridor"))       # one column per metric

Plugins written in Python: advpr.detector, advpr.attack, advpr.defence,
advpr.matcher and advpr.navigator decorate a class in a .py file on the
plugin path (advpr.plugin has the details).
"""
from .plugin import attack, defence, detector, matcher, navigator, param  # noqa: F401
from .results import load, load_runs, wide  # noqa: F401
from .door import Error, Results, live, plugins, run, validate  # noqa: F401

try:
    from ._version import __version__  # noqa: F401  (stamped by the build from the project's version)
except ImportError:  # the source tree itself (tools/load_results.py puts it on the path): no build, no version
    __version__ = "unbuilt"
