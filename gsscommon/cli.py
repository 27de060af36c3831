"""The exit-status scheme every command of the project follows (docs/tools.md, "Exit status"):

    0 ok; 1 rejected, not certified, or a run that ended with a recorded error; 2 bad input
    (the message names the field or flag); 3 an internal error (a traceback); 130 / 143
    interrupted by SIGINT / SIGTERM.

`guarded` runs a main function under it: a traceback never exits 1 (which would read as
"rejected"), and Ctrl-C prints one line, not a KeyboardInterrupt traceback.
"""
from __future__ import annotations

import sys
import traceback
from collections.abc import Callable

EXIT_OK = 0
EXIT_REJECTED = 1
EXIT_USAGE = 2
EXIT_INTERNAL = 3
EXIT_SIGINT = 130


def guarded(prog: str, main: Callable[[], int | None]) -> int:
    """main()'s exit status under the scheme above."""
    try:
        status = main()
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_SIGINT
    except SystemExit as exc:  # argparse (2) and explicit exits keep their status
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else EXIT_USAGE)
    except BrokenPipeError:  # output piped into a closed reader (| head): not an error of ours
        return EXIT_OK
    except Exception:  # noqa: BLE001 (the whole point: any other exception is internal)
        traceback.print_exc()
        print(f"{prog}: internal error (exit status {EXIT_INTERNAL}); please report it with the trace above",
              file=sys.stderr)
        return EXIT_INTERNAL
    return EXIT_OK if status is None else int(status)
