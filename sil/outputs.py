"""A run's output folder: checked before the run (creating nothing), locked for the run, filled
in a staging folder beside it and swapped in whole at the end; only a folder a run wrote (its
marker, RUN_MARKER) is ever replaced."""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from sil.errors import UsageError

RUN_MARKER = ".gss-sil-run"  # in every folder this runner wrote: only such a folder is replaced
NAME_MAX = 255 - len(".partial.") - 8  # the staging folder's name: .<name>.partial.<pid>


def check_out(out_arg: str | None, default: Path, keep: Path | None = None, keep_kind: str = "scenario file") -> Path:
    """The output folder, checked before the run, creating nothing: a folder (or none yet) in a
    writable place, either new, empty, or one a run wrote (it is replaced whole at the end), not
    a symbolic link, not inside another run's folder, not holding the input file keep (its kind:
    keep_kind). default: the folder when out_arg is None."""
    if out_arg is not None and not out_arg.strip():
        raise UsageError("--out: an empty path (give a folder, or leave --out out for out/<scenario>)")
    out = Path(out_arg).expanduser() if out_arg is not None else default
    try:
        return _check_out(Path(os.path.abspath(out)), keep, keep_kind)
    except OSError as exc:  # a name too long, a loop of links, ...
        raise UsageError(f"--out {out}: {exc.strerror or exc}") from None


def _check_name(out: Path) -> Path:
    """Not the root, a name the staging folder can extend, not a link; the links above it resolved."""
    if out == Path(out.anchor):
        raise UsageError(f"--out {out}: the root folder cannot be a run folder")
    if len(out.name.encode()) > NAME_MAX:
        raise UsageError(f"--out {out}: a folder name of at most {NAME_MAX} bytes")
    if out.is_symlink():
        raise UsageError(f"--out {out}: is a symbolic link; give the folder itself (a run replaces it whole)")
    out = out.parent.resolve() / out.name  # the links above it resolved: one real place
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: is a file, not a folder")
    return out


def _existing_parent(out: Path) -> Path:
    """The nearest folder above out that exists (a file there is refused), and no run's folder
    above it."""
    existing = None
    for parent in out.parents:
        if existing is None and (parent.exists() or parent.is_symlink()):
            if not parent.is_dir():
                raise UsageError(f"--out {out}: below {parent}, which is a file")
            existing = parent
        if (parent / RUN_MARKER).exists():
            raise UsageError(f"--out {out}: inside the run folder {parent}, which a run replaces whole")
    return existing


def _check_out(out: Path, keep: Path | None, keep_kind: str) -> Path:
    out = _check_name(out)
    existing = _existing_parent(out)
    if out.is_dir() and any(out.iterdir()) and not is_run_folder(out):
        raise UsageError(f"--out {out}: a folder with other files in it (no {RUN_MARKER}): choose a new or "
                         f"empty folder; a run replaces its whole output folder")
    if keep is not None and Path(os.path.abspath(keep)).resolve().is_relative_to(out):
        raise UsageError(f"--out {out}: holds the {keep_kind} {keep}; a run replaces its whole folder")
    probe = existing / f".gss-probe.{os.getpid()}"
    try:
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write in {existing} ({exc.strerror or exc})") from None
    return out


# What runs wrote before they marked their folders (a folder of these only is a run's)
LEGACY_OUTPUTS = {"node.log", "sil.lcmlog", "trajectory.csv", "summary.json", "report.md", "transient.png",
                  "geographic_bounds.png", "delta_v.png", "modes.png", "linear_residual.png", "economy.png",
                  "alpha_sweep.png"}


def is_run_folder(path: Path) -> bool:
    """A folder a run wrote: it has the marker, or (written before the marker existed) a
    summary.json and nothing but a run's outputs and alpha_* folders of them."""
    if (path / RUN_MARKER).exists():
        return True
    if not (path / "summary.json").exists():
        return False

    def only_outputs(folder: Path, depth: int) -> bool:
        for entry in folder.iterdir():
            if entry.is_dir() and not entry.is_symlink() and depth == 0 and entry.name.startswith("alpha_"):
                if not only_outputs(entry, 1):
                    return False
            elif not (entry.is_file() and entry.name in LEGACY_OUTPUTS):
                return False
        return True
    return only_outputs(path, 0)


def clear_stale_staging(out: Path) -> None:
    """Staging folders of runs that were killed (SIGKILL, a crash): their process is gone."""
    for stale in out.parent.glob(f".{glob_escape(out.name)}.partial.*"):
        pid = stale.name.rsplit(".", 1)[-1]
        if pid.isdigit() and not Path(f"/proc/{pid}").exists():
            shutil.rmtree(stale, ignore_errors=True)


def glob_escape(name: str) -> str:
    return re.sub(r"([*?\[])", r"[\1]", name)


def lock_out(out: Path):
    """An exclusive lock on the output folder for the whole run (a file beside it): a second run
    into the same folder at the same time is refused instead of interleaving its files."""
    import fcntl
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(out.parent / f".{out.name}.lock", os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise UsageError(f"--out {out}: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise UsageError(f"--out {out}: another run is writing into it") from None
    return fd


def swap_in(staging: Path, out: Path) -> None:
    """Replace out by the finished staging folder: renames in one file system, so the folder
    never holds two runs' files, and a reader sees the old run or the new, not a mixture."""
    old = None
    if out.exists():
        old = out.parent / f".{out.name}.old.{os.getpid()}"
        out.rename(old)
    staging.rename(out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
