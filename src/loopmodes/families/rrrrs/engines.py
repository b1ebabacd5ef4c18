"""The values of ``engine=`` for which an RRRRS takes its family's own route (no imports,
so that finding the family stays cheap)."""

ENGINES = ("auto", "structured", "singular")
"""``auto`` and ``structured``: the structured route; ``singular``: the structured route
checked against Singular's components."""
