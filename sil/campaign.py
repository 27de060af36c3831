"""Monte Carlo campaigns of SIL runs on Dask distributed: a local cluster by default, or an
existing one (`dask scheduler` / `dask worker`) with --scheduler.

    python -m sil.campaign --campaign sil/campaigns/smoke.toml --out DIR [--workers N]
                           [--scheduler tcp://HOST:PORT] [--only RUN_ID]

A campaign file names a base scenario, the number of runs, a seed and distributions for any
scenario field (docs/sil.md, "Campaigns"). Run k's parameters come from (seed, k) alone, so a
run is reproducible by itself (--only k) and the campaign is the same for any number of
workers. Each task is one `python -m sil.run` in its own network namespace on its worker; its
summary and a compact series travel back to this client (workers need not share a file system
with it). Results are kept per run in DIR/runs/ as they arrive: a re-run into the same folder
skips the runs done (resumable after a crash or Ctrl-C). Outputs: runs.parquet (one row per
run), campaign.json, report.md and plots.

Exit status: 0 every run completed; 1 some runs failed (recorded with their errors); 2 bad
input; 3 an internal error; 130 / 143 interrupted (the runs done are kept).
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from gsscommon.cli import EXIT_OK, EXIT_REJECTED, EXIT_USAGE, guarded
from gsscommon.progress import progress
from sil import scenario as scn

ROOT = Path(__file__).resolve().parents[1]
SERIES_POINTS = 400  # the compact per-run series: at most this many samples of the trajectory
SERIES = ("t_s", "lon_err_deg", "lat_err_deg", "ellipsoid_level")  # ... of these columns
# The summary keys a campaign keeps per run (scalars; nested ones flattened with "."), besides
# its inputs.
SUMMARY_KEYS = ("steps", "steps_planned", "complete", "simulated_s", "wall_s", "delta_v_mps", "delta_v_mps_per_year",
                "max_position_error_km", "max_longitude_error_deg", "max_latitude_error_deg", "max_ellipsoid_level",
                "outside_onboard_ellipsoid", "outside_onboard_ellipsoid_while_f_within_bound", "guaranteed_steps",
                "steps_with_f_above_bound", "saturated_steps", "max_f_kmps2", "q_effective_kmps2", "delta_v_ratio",
                "delta_v_min_mps_per_year", "inside_allocated_box", "crashes", "nonfinite_commands",
                "steps_outside_guaranteed_set", "first_step_outside_guaranteed_set")
# A field's unit is the suffix of its name (the project's naming rule); "" for a unitless field.
# The scenario fields that seed a run's random streams: set per run by the campaign.
RUN_STREAMS = ("faults.seed", "navigation.seed")
UNITS = ("km", "kmps", "kmps2", "deg", "s", "days", "m2pkg")


class CampaignError(ValueError):
    pass


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


Num = Annotated[float, Field(allow_inf_nan=False)]


class Uniform(_Strict):
    dist: Literal["uniform"]
    low: Num | list[Num]
    high: Num | list[Num]
    unit: str = ""


class Normal(_Strict):
    dist: Literal["normal"]
    mean: Num | list[Num]
    std: Annotated[float, Field(ge=0, allow_inf_nan=False)] | list[Annotated[float, Field(ge=0, allow_inf_nan=False)]]
    unit: str = ""


class Choice(_Strict):
    dist: Literal["choice"]
    values: Annotated[list, Field(min_length=1)]
    unit: str = ""


class CampaignFile(_Strict):
    name: Annotated[str, Field(pattern=scn.NAME_PATTERN)]
    description: str = ""
    base: str                                         # a scenario file (relative: to the campaign file)
    runs: Annotated[int, Field(ge=1, le=100_000)]
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 1
    duration_days: Annotated[float, Field(gt=0, le=36525, allow_inf_nan=False)] | None = None
    vary: dict[str, Annotated[Uniform | Normal | Choice, Field(discriminator="dist")]] = {}

    @model_validator(mode="after")
    def _ranges(self):
        for key, d in self.vary.items():
            if isinstance(d, Uniform):
                lo, hi = np.atleast_1d(d.low), np.atleast_1d(d.high)
                if lo.shape != hi.shape or np.any(hi < lo):
                    raise ValueError(f"vary.{key}: low and high of one shape with low <= high")
            if isinstance(d, Normal) and np.atleast_1d(d.mean).shape != np.atleast_1d(d.std).shape \
                    and np.atleast_1d(d.std).size != 1:
                raise ValueError(f"vary.{key}: mean and std of one shape (or one std)")
        return self


def unit_of(field: str) -> str:
    """The unit a field's name carries (its last _suffix when it is one of UNITS), else ""."""
    suffix = field.rsplit(".", 1)[-1].rsplit("_", 1)[-1]
    return suffix if suffix in UNITS and "_" in field.rsplit(".", 1)[-1] else ""


def _read_toml(path: Path, what: str) -> dict:
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise CampaignError(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise CampaignError(f"{path}: {exc}") from None


def _check_vary(camp: CampaignFile) -> None:
    """Each varied key is a scenario field (table.field, or a top-level one worth varying) in its unit."""
    known = scn.schema().model_fields
    for key, d in camp.vary.items():
        table, _, field = key.partition(".")
        if field or key not in ("epoch", "duration_days"):
            model = known.get(table).annotation if table in known and field else None
            if model is None or not (isinstance(model, type) and field in model.model_fields):
                raise CampaignError(f"vary.{key}: not a scenario field (give table.field, e.g. control.alpha, or "
                                    f"epoch)")
        if d.unit != unit_of(key):
            raise CampaignError(f"vary.{key}: unit {d.unit!r}, but the field is in {unit_of(key) or 'no unit'!r}")


def load_campaign(path: str | Path) -> tuple[CampaignFile, dict, Path]:
    """The campaign, its base scenario's tables, and the base's path; CampaignError names the field."""
    path = Path(path)
    data = _read_toml(path, "campaign file")
    try:
        camp = CampaignFile.model_validate(data)
    except ValidationError as exc:
        raise CampaignError("\n".join(scn._describe(e).replace("scenario.", "campaign.", 1)
                                      if len(e["loc"]) == 1 else
                                      ".".join(str(x) for x in e["loc"]) + ": " + e["msg"]
                                      for e in exc.errors())) from None
    base = (path.parent / camp.base) if not Path(camp.base).is_absolute() else Path(camp.base)
    if not base.exists():
        base = ROOT / camp.base
    try:
        base_data = tomllib.loads(base.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise CampaignError(f"base: cannot read the scenario {camp.base} ({exc})") from None
    _check_vary(camp)
    try:
        scn.from_dict(base_data, base)
    except scn.ScenarioError as exc:
        raise CampaignError(f"base {camp.base}: {exc}") from None
    return camp, base_data, base


def run_parameters(camp: CampaignFile, k: int) -> dict:
    """Run k's drawn values, from (seed, k) alone (fields in sorted order, one stream per run)."""
    rng = np.random.default_rng([camp.seed, k])
    out = {}
    for key in sorted(camp.vary):
        d = camp.vary[key]
        if isinstance(d, Uniform):
            val = rng.uniform(np.atleast_1d(d.low), np.atleast_1d(d.high))
        elif isinstance(d, Normal):
            mean = np.atleast_1d(d.mean)
            val = rng.normal(mean, np.broadcast_to(np.atleast_1d(d.std), mean.shape))
        else:
            val = d.values[int(rng.integers(len(d.values)))]
            out[key] = val
            continue
        scalar = not isinstance(getattr(d, "low", getattr(d, "mean", None)), list)
        out[key] = float(val[0]) if scalar else [float(x) for x in val]
    # the run's own random streams (navigation noise, message faults) differ from run to run too,
    # unless the campaign varies them; drawn from a stream of their own so that adding a varied
    # field never changes them
    streams = np.random.default_rng([camp.seed, k, 1]).integers(0, 2**63, size=len(RUN_STREAMS))
    for key, val in zip(RUN_STREAMS, streams, strict=True):
        if key not in camp.vary:
            out[key] = int(val)
    return out


def run_scenario(base_data: dict, camp: CampaignFile, k: int, params: dict) -> dict:
    """The base scenario's tables with run k's values (a fresh copy)."""
    data = json.loads(json.dumps(base_data, default=str))
    data["name"] = f"{camp.name}_{k:05d}"
    if camp.duration_days is not None:
        data["duration_days"] = camp.duration_days
    for key, val in params.items():
        table, _, field = key.partition(".")
        if field:
            data.setdefault(table, {})[field] = val
        else:
            data[key] = val
    return data


def read_run(out: Path) -> tuple[dict, dict]:
    """A finished run's kept summary keys and its compact series."""
    s = json.loads((out / "summary.json").read_text())
    summary = {k: s.get(k) for k in SUMMARY_KEYS if k in s}
    gb = s.get("guaranteed_box_deg") or {}
    summary["guaranteed_box_lon_deg"] = gb.get("longitude")
    summary["guaranteed_box_lat_deg"] = gb.get("latitude")
    summary["errors"] = "; ".join(s.get("errors", []))
    counters = s.get("node_counters") or {}
    summary["inconsistent_fixes"] = counters.get("inconsistent_fixes")
    summary["q_raises"] = counters.get("q_raises")
    import pandas as pd  # its C reader: a month at T = 60 s in 0.1 s (numpy's genfromtxt: 1.4 s)
    traj = pd.read_csv(out / "trajectory.csv", usecols=list(SERIES), dtype=float)
    idx = np.unique(np.linspace(0, len(traj) - 1, min(SERIES_POINTS, len(traj))).astype(int)) \
        if len(traj) else np.zeros(0, dtype=int)
    return summary, {c: [float(x) for x in traj[c].to_numpy()[idx]] for c in SERIES}


def run_task(run_id: int, data: dict) -> dict:
    """One SIL run on this worker (its own namespace, through sil.run); the summary and a compact
    series come back; nothing stays on the worker's disk."""
    t0 = time.monotonic()
    tmp = Path(tempfile.mkdtemp(prefix="gss-campaign-"))
    result = {"run_id": run_id, "error": None, "summary": {}, "series": {}}
    try:
        scen = tmp / "scenario.toml"
        scen.write_text(to_toml(data))
        out = tmp / "run"
        t_sil = time.monotonic()
        proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--scenario", str(scen), "--out", str(out)],
                              cwd=ROOT, capture_output=True, text=True, timeout=24 * 3600)
        result["sil_process_s"] = time.monotonic() - t_sil  # the whole sil.run: start-up, lockstep, outputs
        result["exit_status"] = proc.returncode
        if (out / "summary.json").exists():
            result["summary"], result["series"] = read_run(out)
        # exit 1 with a complete run and no recorded error: not certified (a guaranteed set missed
        # the truth), a result of the run, counted in the report, not a failure of the campaign
        uncertified = proc.returncode == 1 and result["summary"].get("steps_outside_guaranteed_set") and \
            not result["summary"].get("errors")
        if proc.returncode != 0 and not uncertified:
            lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
            result["error"] = (lines[-1] if lines else f"sil.run exited {proc.returncode}")[:500]
    except Exception as exc:  # noqa: BLE001 (recorded: a failed run must not stop the campaign)
        result["error"] = f"{exc.__class__.__name__}: {exc}"[:500]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    result["task_wall_s"] = time.monotonic() - t0
    return result


def to_toml(data: dict) -> str:
    """A scenario's tables as TOML (top-level values first, then one [table] each)."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(float(v)) if isinstance(v, float) else str(v)
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return json.dumps(str(v))
    lines = [f"{k} = {val(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {val(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


# a finished task's result is fetched from its worker; if that worker died meanwhile, the scheduler
# recomputes it and result() would wait for as long as that takes (forever with no workers left)
RESULT_TIMEOUT_S = 120.0


def start_client(workers: int, scheduler: str | None):
    """A Dask client: on the given scheduler, or on a local cluster of `workers` processes (one
    thread each: a SIL run is one process pair) bound to 127.0.0.1."""
    from distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler, timeout="30s"), None
    # Ctrl-C reaches the whole process group: the worker processes inherit an ignored SIGINT (and so
    # do not die printing tracebacks); each SIL run installs its own handler and stops cleanly
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=logging.ERROR)
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def write_outputs(out: Path, camp: CampaignFile, results: list[dict], meta: dict) -> None:
    import pandas as pd

    from sil import campaign_report
    rows = []
    for r in sorted(results, key=lambda r: r["run_id"]):
        row = {"run_id": r["run_id"], "error": r["error"], "task_wall_s": r.get("task_wall_s")}
        row.update({f"in.{k}": (json.dumps(v) if isinstance(v, list) else v) for k, v in r["params"].items()})
        row.update(r["summary"])
        rows.append(row)
    df = pd.DataFrame(rows)
    df.to_parquet(out / "runs.parquet", index=False)
    (out / "campaign.json").write_text(json.dumps(meta, indent=1) + "\n")
    campaign_report.write(out, camp, df, results, meta, streams=RUN_STREAMS)


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="python -m sil.campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaign", required=True, help="campaign file (sil/campaigns/*.toml)")
    ap.add_argument("--out", required=True, help="output folder (created; a re-run resumes in it)")
    ap.add_argument("--workers", type=int, default=None,
                    help="local cluster: worker processes [the CPUs available]; ignored with --scheduler")
    ap.add_argument("--scheduler", help="submit to this Dask scheduler (tcp://HOST:PORT) instead of a local cluster")
    ap.add_argument("--only", type=int, metavar="RUN_ID", help="run this one run only (its parameters are the "
                                                               "campaign's run RUN_ID)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap.parse_args(argv)


def check_args(args, camp: CampaignFile) -> tuple[int, Path]:
    """The worker count and the output folder (its runs/ made, its definition stamped); CampaignError
    names the flag."""
    workers = args.workers if args.workers is not None else len(os.sched_getaffinity(0))
    if not 1 <= workers <= 256:
        raise CampaignError(f"--workers: in 1..256, got {workers}")
    if args.only is not None and not 0 <= args.only < camp.runs:
        raise CampaignError(f"--only: a run id in 0..{camp.runs - 1}, got {args.only}")
    if args.scheduler and not args.scheduler.startswith(("tcp://", "tls://", "inproc://")):
        raise CampaignError(f"--scheduler: an address tcp://HOST:PORT, got {args.scheduler!r}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise CampaignError(f"--out {out}: is a file")
    try:
        (out / "runs").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CampaignError(f"--out {out}: {exc.strerror or exc}") from None
    return workers, out


def stamp_definition(out: Path, camp: CampaignFile, base_data: dict) -> None:
    """The campaign's definition beside its runs: a re-run into another campaign's folder is refused."""
    stamp = json.dumps({"campaign": camp.model_dump(), "base": base_data}, sort_keys=True, default=str)
    ident = out / "campaign_definition.json"
    if ident.exists() and ident.read_text() != stamp:
        raise CampaignError(f"--out {out}: holds another campaign's runs (its definition differs); choose another "
                            f"folder")
    ident.write_text(stamp)


def plan_runs(camp: CampaignFile, base_data: dict, base: Path, ids: list[int], runs_dir: Path):
    """Every run's scenario validated before anything starts: (to do, results kept or failed now,
    the ids failed now). A draw out of range is a failed run; a run done before is kept."""
    todo, results, failed_now = [], [], []
    for k in ids:
        params = run_parameters(camp, k)
        done = runs_dir / f"{k:05d}.json"
        if done.exists():
            results.append(json.loads(done.read_text()))
            continue
        data = run_scenario(base_data, camp, k, params)
        try:
            scn.from_dict(data, base)
        except scn.ScenarioError as exc:
            r = {"run_id": k, "params": params, "error": f"scenario: {exc}"[:500], "summary": {}, "series": {},
                 "task_wall_s": 0.0, "exit_status": 2}
            done.write_text(json.dumps(r))
            results.append(r)
            failed_now.append(k)
            continue
        todo.append((k, params, data))
    return todo, results, failed_now


class Execution:
    """The campaign's runs on the cluster: submitted, collected as they finish (each written to
    runs/ at once, so a re-run resumes), stopped at a signal."""

    def __init__(self, camp: CampaignFile, runs_dir: Path, quiet: bool):
        self.camp, self.runs_dir, self.quiet = camp, runs_dir, quiet
        self.sig = None
        self.startup = 0.0
        self.address = None
        self.n_workers = 0

    def on_signal(self, signum, _frame):
        self.sig = signum

    def take(self, fut, k: int, params: dict) -> dict | None:
        """A finished run's result (None: interrupted, a resume redoes it)."""
        try:
            r = fut.result(timeout=RESULT_TIMEOUT_S)
        except Exception as exc:  # noqa: BLE001 (a worker lost: recorded, the campaign goes on)
            r = {"run_id": k, "error": f"task: {exc.__class__.__name__}: {exc}"[:500], "summary": {},
                 "series": {}, "task_wall_s": None}
        r["params"] = params
        if r.get("exit_status") in (130, 143):  # the run itself was interrupted (Ctrl-C reaches the local
            self.sig = self.sig or signal.SIGINT  # workers' runs): a resume redoes it
            return None
        (self.runs_dir / f"{k:05d}.json").write_text(json.dumps(r))
        return r

    def collect(self, futures: dict, results: list, t0: float) -> None:
        from distributed import wait
        pending = set(futures)
        done_n = 0
        while pending and self.sig is None:
            try:  # wake up every second: a signal (or lost workers) must not leave the client waiting
                finished, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            for fut in finished:
                if self.sig is not None:  # the local workers may be gone with the signal: a result held
                    break  # by a dead worker is recomputed, never delivered; a resume redoes the run
                done_n += 1
                r = self.take(fut, *futures[fut])
                if r is None:
                    continue
                results.append(r)
                if not self.quiet:
                    eta = (time.monotonic() - t0) / done_n * (len(futures) - done_n)
                    progress(f"campaign {self.camp.name}", done_n, len(futures), f"ETA {eta:.0f} s")

    def run(self, todo: list, results: list, workers: int, scheduler: str | None) -> float:
        """Run the runs to do; returns the start of the runs' wall time (after the cluster's start)."""
        t0 = time.monotonic()
        self.address, self.n_workers = scheduler, workers
        if not todo:
            return t0
        client, cluster = start_client(workers, scheduler)
        self.startup = time.monotonic() - t0
        t0 = time.monotonic()  # the runs' wall time from here: the cluster's start is reported apart
        self.address = client.scheduler.address
        self.n_workers = len(client.scheduler_info()["workers"])
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self.on_signal)
        try:
            futures = {client.submit(run_task, k, data, key=f"{self.camp.name}-{k:05d}", pure=False): (k, params)
                       for k, params, data in todo}
            self.collect(futures, results, t0)
        finally:
            client.close(timeout=10)
            if cluster is not None:
                cluster.close(timeout=10)
        return t0


def _ratio(a: float | None, b: float | None) -> float | None:
    """a / b, None when either is None or b is not > 0."""
    return a / b if a is not None and b is not None and b > 0 else None


def campaign_meta(camp: CampaignFile, ex: Execution, ids, todo, results, skipped: int, wall: float) -> dict:
    """campaign.json: what ran, on what, how long, and the engine's cost per run."""
    failures = [r["run_id"] for r in results if r["error"]]
    executed = [r for r in results if r["run_id"] in {k for k, _, _ in todo}]
    n = len(executed)
    sil_wall = sum((r.get("sil_process_s") or 0.0) for r in executed)
    task_wall = sum((r.get("task_wall_s") or 0.0) for r in executed)

    def per_run(x: float) -> float | None:
        return x / n if n else None

    # the engine's cost: worker time not spent inside sil.run (scheduling, transfer, idle ends)
    engine = per_run(wall * ex.n_workers - sil_wall)
    return {"engine": "dask", "scheduler": ex.address or "local", "workers": ex.n_workers, "runs": camp.runs,
            "selected": len(ids), "done": len(results), "executed": n, "skipped": skipped,
            "failures": len(failures), "failed_runs": failures, "wall_s": wall, "cluster_start_s": ex.startup,
            "runs_per_hour": _ratio(3600.0 * n, wall if n else 0.0),
            "sil_process_s": sil_wall, "task_wall_s": task_wall,
            "task_overhead_per_run_s": per_run(task_wall - sil_wall), "engine_overhead_per_run_s": engine,
            "engine_overhead_fraction": _ratio(engine, per_run(sil_wall)),
            "complete": len(results) == len(ids),
            "interrupted": signal.Signals(ex.sig).name if ex.sig is not None else None,
            "seed": camp.seed, "base": camp.base}


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        camp, base_data, base = load_campaign(args.campaign)
    except CampaignError as exc:
        print(f"sil.campaign: {args.campaign}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        workers, out = check_args(args, camp)
        stamp_definition(out, camp, base_data)
    except CampaignError as exc:
        print(f"sil.campaign: {exc}", file=sys.stderr)
        return EXIT_USAGE
    ids = [args.only] if args.only is not None else list(range(camp.runs))
    todo, results, failed_now = plan_runs(camp, base_data, base, ids, out / "runs")
    skipped = len(results) - len(failed_now)
    ex = Execution(camp, out / "runs", args.quiet)
    t0 = ex.run(todo, results, workers, args.scheduler)
    wall = time.monotonic() - t0
    meta = campaign_meta(camp, ex, ids, todo, results, skipped, wall)
    write_outputs(out, camp, results, meta)
    print(f"sil.campaign: {camp.name}: {len(results)} of {len(ids)} runs ({meta['executed']} now, {skipped} kept), "
          f"{meta['failures']} failed, {wall:.0f} s on {ex.n_workers} workers -> {out}")
    if ex.sig is not None:
        return 128 + ex.sig
    return EXIT_OK if not meta["failures"] else EXIT_REJECTED


if __name__ == "__main__":
    sys.exit(guarded("sil.campaign", main))
