"""Exceptions raised by loopmodes.

`InputError` is for anything a user gave (a file, a field, a command-line value) that
cannot be used; the CLI turns it into a one-line message and exit code 2.
`AnalysisError` is for an analysis that could not be carried out on valid input (exit 1).
"""

from __future__ import annotations


class LoopmodesError(Exception):
    """Base class of every error loopmodes raises on purpose."""


class InputError(LoopmodesError, ValueError):
    """A user-supplied value cannot be used.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    source : str, optional
        The file (or ``"--set"``, ``"--theta1"``, ...) the value came from.
    field : str, optional
        The field inside the source, e.g. ``"joints[2].alpha"``.
    """

    def __init__(self, message: str, *, source: str | None = None, field: str | None = None):
        self.message = message
        self.source = source
        self.field = field
        super().__init__(str(self))

    def __str__(self) -> str:
        parts = [p for p in (self.source, self.field) if p]
        return ": ".join([*parts, self.message])

    def located(self, *, source: str | None = None, field: str | None = None) -> InputError:
        """Return a copy with the source and/or a field prefix filled in."""
        if field and self.field:
            field = (
                f"{field}.{self.field}" if not self.field.startswith("[") else field + self.field
            )
        return InputError(self.message, source=self.source or source, field=field or self.field)


class NotAssemblable(InputError):
    """The loop cannot be assembled: no real configuration closes it (field ``joints``).

    A sweep records such a member as a class of its own ("cannot be assembled"), not as
    a failure.
    """


class AnalysisError(LoopmodesError, RuntimeError):
    """An analysis could not be completed on valid input."""
