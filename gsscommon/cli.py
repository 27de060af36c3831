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
from datetime import datetime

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


def add_station_args(parser) -> None:
    """The tools' shared arguments of a station and a span: --lambda-deg, --epoch, --days."""
    parser.add_argument("--lambda-deg", type=float, default=45.0, help="station longitude, deg east [45]")
    parser.add_argument("--epoch", default="2026-03-20T00:00:00Z", help="start, ISO 8601 UTC [2026-03-20T00:00:00Z]")
    parser.add_argument("--days", type=float, default=365.25, help="span, days [365.25]")


def station_epoch(prog: str, args) -> datetime | None:
    """The epoch of add_station_args, with --lambda-deg checked against the flight software's
    declaration; None after printing what is wrong (exit 2)."""
    from gsscommon import names
    from gsscommon.utc import parse_utc
    try:
        epoch = parse_utc(args.epoch)
    except ValueError:
        print(f"{prog}: --epoch: not an ISO 8601 time: {args.epoch!r}", file=sys.stderr)
        return None
    p = names.param("lambda-deg")
    if names.out_of_range(p, args.lambda_deg):
        print(f"{prog}: --lambda-deg: must be {p['must']}, got {args.lambda_deg!r}", file=sys.stderr)
        return None
    return epoch
