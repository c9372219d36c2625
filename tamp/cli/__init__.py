"""The command line of docs/format.md. Only this module prints.

- **Exit codes.** 0 success; 1 a negative answer (no plan found, plan invalid; for ``bench``
  a returned plan that fails validation, since "no plan" is one of its results); 2 bad input
  (an unreadable or invalid file, an unknown option, an output that is an input or cannot be
  written) with one line ``dlotamp: error: FILE: FIELD: what`` and no traceback (``--debug``
  shows it). Ctrl-C exits 130 and SIGTERM 143 (128 + the signal), after the one line
  ``dlotamp: interrupted``: both unwind the stack, so cleanup runs and no partial output is
  left. A closed stdout (``dlotamp check X | head -1``) ends quietly with 141, the status of
  a tool killed by SIGPIPE such as ``yes | head -1``, which ``set -o pipefail`` sees alike.
- **Streams.** stdout holds the result: a summary, a table, or with ``--json`` exactly one
  JSON document. stderr holds messages and progress: a live bar only when stderr is a
  terminal; ``-v`` logs each stage instead, ``-q`` silences progress and informational
  lines. ``-v``, ``-q`` and ``--debug`` go before or after the subcommand.
- **Outputs** are written atomically (a failed write leaves the previous file as it was),
  never over an input file; a device such as ``/dev/null`` is written in place.
"""

from tamp.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
