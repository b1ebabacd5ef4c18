"""The analysis of one mechanism: motion modes (`modes`), local mobility (`local`),
configuration paths (`paths`) and everything together (`analyze`).

Typical use::

    from loopmodes.analysis import analyze
    result = analyze(mechanism)
"""

from loopmodes.lazy import lazy_exports

__all__ = ["analyze"]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "analyze": "loopmodes.analysis.analyze",
    },
)
