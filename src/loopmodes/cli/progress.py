"""Progress messages of a command, on standard error."""

from __future__ import annotations

import sys


def progress(name: str):
    """A printer of progress messages ``loopmodes: NAME: MESSAGE ...``."""

    def say(message: str) -> None:
        print(f"loopmodes: {name}: {message} ...", file=sys.stderr, flush=True)

    return say
