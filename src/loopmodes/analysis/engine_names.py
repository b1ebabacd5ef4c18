"""The names of the routes to a loop's components: one list for the engines, the API's
checks and the command line's choices (no imports, so that ``--help`` stays fast)."""

AUTO_ORDER = ("elimination", "msolve", "structured", "singular", "witness", "modular")
"""The order in which ``engine="auto"`` tries the engines (`loopmodes.analysis.engines`)."""

ENGINES = ("auto", *AUTO_ORDER)
"""Every value of ``engine=`` (``--engine``)."""
