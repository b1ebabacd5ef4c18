"""Sweeps: classify whole families of architectures, on this machine or a Dask cluster.

`load_family` reads a family file (`family`); `classify` gives the lean classification of
one architecture (`classify`); `run_sweep` classifies every member of a family into a
results folder that survives interruption (`runner`, `store`, `engines`); `summary` and
`signature_map` show the results.
"""

from loopmodes.lazy import lazy_exports

__all__ = ["Classification", "Family", "Member", "classify", "load_family", "parse_family"]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "Classification": "loopmodes.sweep.classify",
        "Family": "loopmodes.sweep.family",
        "Member": "loopmodes.sweep.family",
        "classify": "loopmodes.sweep.classify",
        "load_family": "loopmodes.sweep.family",
        "parse_family": "loopmodes.sweep.family",
    },
)
