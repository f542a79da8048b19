"""The implicit path's step error on the densest flocculation case: whether its statistics
converge in dt, and to the explicit path's.

    python benchmarks/run.py --only floc_step [--quick]
    python benchmarks/bench_floc_step.py OUT [--quick] [--case nL3_40]

The agreement benchmark (``bench_floc_agreement.py``) found at ``nL^3 = 40`` a paired
(same placement) difference of the implicit path at the shipped step from the explicit
one well outside its interval, though within the Welch interval.  Here the implicit path
runs that case (the same seeds, window and tolerance) at the shipped step and at its half
and quarter.  For each quantity: the mean over seeds at each step, the per-seed
difference from each step to its half, and the first-order extrapolation to dt = 0 from
the two smallest steps (2 q(dt/2) - q(dt) per seed).  A step error of first order shows
as differences that halve with the step; if the agreement benchmark's explicit runs are
in ``OUT/runs`` (its records), each step is also compared with them seed by seed.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path


from bench_floc_agreement import (DT_IMPLICIT, QUANTITIES, QUICK, QUICK_WINDOW, SEEDS, WINDOW, _merged, one_run,
                                  paths)
from pyfiberlmp.analysis import replicate_interval

STEPS = (DT_IMPLICIT, DT_IMPLICIT / 2, DT_IMPLICIT / 4)
CASE = "nL3_40"


def _interval(values: list[float]) -> dict:
    return replicate_interval(values)._asdict()


def _by_seed(runs: list[dict], q: str) -> dict[int, float]:
    return {r["seed"]: r[q] for r in runs if "error" not in r}


def compare(steps: dict[float, list[dict]], explicit: list[dict]) -> list[dict]:
    """Per quantity: each step's mean over seeds, paired differences step to half step and to
    the explicit runs, and the first-order extrapolation from the two smallest steps."""
    rows = []
    dts = sorted(steps, reverse=True)
    for q in QUANTITIES:
        ref = _by_seed(explicit, q)
        row = {"quantity": q, "steps": {}, "explicit": _interval(list(ref.values())) if ref else None}
        for k, dt in enumerate(dts):
            here = _by_seed(steps[dt], q)
            entry = {"mean": _interval(list(here.values()))}
            if k + 1 < len(dts):
                half = _by_seed(steps[dts[k + 1]], q)
                entry["to_half"] = _interval([half[s] - here[s] for s in sorted(here.keys() & half.keys())])
            if ref:
                entry["to_explicit"] = _interval([here[s] - ref[s] for s in sorted(here.keys() & ref.keys())])
            row["steps"][dt] = entry
        coarse, fine = (_by_seed(steps[dt], q) for dt in dts[-2:])
        row["extrapolated"] = _interval([2 * fine[s] - coarse[s] for s in sorted(coarse.keys() & fine.keys())])
        rows.append(row)
    return rows


def _markdown(rows: list[dict], runs: list[dict], window: tuple[float, float], quick: bool) -> str:
    def iv(d: dict | None) -> str:
        return "-" if not d or d["n"] == 0 else f"{d['mean']:.4g} +/- {d['half_width']:.2g} (n {d['n']})"

    dts = sorted({r["dt"] for r in runs}, reverse=True)
    lines = [f"`inputs/floc_helix.toml` with {CASE}{' (--quick: box 1.25 L)' if quick else ''}, implicit contacts "
             f"(tol 1e-4) at {', '.join(f'{d:g}' for d in dts)} strain per step, seeds {', '.join(map(str, SEEDS))}; "
             f"means over strain {window[0]:g}-{window[1]:g}, Student-t 95% intervals over seeds. 'to half': the "
             "per-seed difference q(dt/2) - q(dt); 'to explicit': q(dt) - q_explicit per seed (the agreement "
             "benchmark's explicit runs, where present); extrapolated: 2 q(dt/2) - q(dt) from the two smallest steps.",
             "", "| quantity | dt | mean | to half | to explicit |", "|---|---|---|---|---|"]
    for r in rows:
        for dt, e in r["steps"].items():
            lines.append(f"| {r['quantity']} | {dt:g} | {iv(e['mean'])} | {iv(e.get('to_half'))} | "
                         f"{iv(e.get('to_explicit'))} |")
        lines.append(f"| {r['quantity']} | 0 (extrapolated) | {iv(r['extrapolated'])} | - | - |")
        lines.append(f"| {r['quantity']} | explicit | {iv(r['explicit'])} | - | - |")
    lines += ["", "| dt | seed | wall s | stopped |", "|---|---|---|---|"]
    lines += [f"| {r['dt']:g} | {r['seed']} | {r['wall_s']:.0f} | {r.get('error', '-')} |" for r in runs]
    return "\n".join(lines)


def run(outdir: Path, quick: bool = False, case: str = CASE) -> dict:
    outdir = Path(outdir)
    kept = outdir / "runs"
    kept.mkdir(parents=True, exist_ok=True)
    window = QUICK_WINDOW if quick else WINDOW
    base = QUICK if quick else {}
    implicit = paths(window)["implicit"]
    steps: dict[float, list[dict]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for dt in STEPS:
            settings = {"window": list(window), "quick": quick, "dt": dt}
            for seed in SEEDS:
                # each run's record is kept: a benchmark stopped part way continues where it was
                record = kept / f"{case}-implicit-dt{dt:g}-seed{seed}.json"
                old = json.loads(record.read_text()) if record.exists() else None
                if old is not None and old["settings"] == settings:
                    r = old["run"]
                else:
                    r = one_run(case, "implicit", seed, _merged(base, implicit, {"run": {"dt": dt}}), window, Path(tmp))
                    record.write_text(json.dumps({"settings": settings, "run": r}))
                steps.setdefault(dt, []).append(r)
                print(f"[floc_step] {json.dumps(r)}", flush=True)
    # the agreement benchmark's explicit runs of the case, if it ran into the same folder
    explicit = []
    for seed in SEEDS:
        record = kept / f"{case}-explicit-seed{seed}.json"
        if record.exists():
            old = json.loads(record.read_text())
            if old["settings"]["window"] == list(window) and old["settings"]["quick"] == quick:
                explicit.append(old["run"])
    rows = compare(steps, explicit)
    runs = [r for dt in STEPS for r in steps[dt]]
    return {"name": "floc_step", "results": {"runs": runs, "comparison": rows, "window": window},
            "markdown": _markdown(rows, runs, window, quick), "figures": []}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", type=Path)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--case", default=CASE)
    args = p.parse_args(argv)
    r = run(args.out, args.quick, args.case)
    (args.out / "floc_step.json").write_text(json.dumps(r["results"], indent=2, default=float))
    (args.out / "floc_step.md").write_text(r["markdown"] + "\n")
    print(r["markdown"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
