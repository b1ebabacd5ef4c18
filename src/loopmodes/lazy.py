"""Public names of a package imported on first use (PEP 562), so that importing the package
(``loopmodes --help``, an input error) does not load SymPy, SciPy and the engines.

Typical use, in a package's ``__init__.py``::

    __getattr__, __dir__ = lazy_exports(__name__, {"analyze": "loopmodes.analysis.analyze"})
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping


def lazy_exports(
    package: str, where: Mapping[str, str]
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package whose public names live in
    submodules.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (for the error message).
    where : mapping of str to str
        Public name -> the module that defines it.

    Returns
    -------
    getattr, dir : callables
        To assign to the package's ``__getattr__`` and ``__dir__``.
    """
    table = dict(where)

    def __getattr__(name: str) -> object:
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        # Kept in the package: where the name is also a submodule's (``analysis.analyze``),
        # importing that submodule has just bound the name to the module, which ``from
        # package import name`` would then return instead of the function.
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(table)

    return __getattr__, __dir__
