"""Command-line interface: a thin shell over the Python API.

Exit codes: 0 success, 1 the analysis failed (or did not finish within ``--timeout``),
2 bad input (file, field, value). Every command runs under one time budget
(``--timeout``, `loopmodes.limits`), the loader included.

`main` runs a command; the arguments are in `loopmodes.cli.parser`, the commands in
`loopmodes.cli.commands`, the results folder in `loopmodes.cli.results`.
"""

from __future__ import annotations

import os
import sys

from loopmodes.cli.parser import build_parser
from loopmodes.errors import AnalysisError, InputError
from loopmodes.limits import (
    DEFAULT_TIMEOUT,
    Deadline,
    TimeLimitExceeded,
    Watchdog,
    kill_descendants,
)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``loopmodes`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    whole = getattr(args, "whole_command_timeout", True)  # a sweep limits each member instead
    args.deadline = Deadline.after(getattr(args, "timeout", DEFAULT_TIMEOUT) if whole else None)
    try:
        with Watchdog(args.deadline, f"loopmodes {args.command}"):
            return args.run(args)
    except InputError as exc:
        print(f"loopmodes: error: {exc}", file=sys.stderr)
        return 2
    except TimeLimitExceeded as exc:
        kill_descendants()  # a Singular run in a background thread ends with the command
        print(
            f"loopmodes: {args.command}: {exc} (the time limit of the command; raise it with "
            "--timeout S)",
            file=sys.stderr,
        )
        return 1
    except AnalysisError as exc:
        print(f"loopmodes: analysis failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        kill_descendants()  # external programs run in their own sessions: Ctrl-C misses them
        print("loopmodes: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. piped into head: stop quietly
        sys.stdout = open(os.devnull, "w")
        return 0
