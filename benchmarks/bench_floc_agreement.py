"""Implicit against explicit contacts on the flocculation scene: whether dense frictional
suspensions at ten times the explicit step give the explicit path's statistics.

    python benchmarks/run.py --only floc_agreement [--quick]
    python benchmarks/bench_floc_agreement.py OUT [--quick] [--cases floc_helix,S_eff_1]

Each case is ``inputs/floc_helix.toml`` with one change (nL^3 = 40, S_eff = 1 or 10),
run with ``SEEDS`` independent placements by each path: explicit contacts at
``DT_EXPLICIT`` strain per step (halved where a joint opens, so that the explicit path
is stable over the window), and
implicit contacts at ``DT_IMPLICIT``, ten times the scene's explicit step.  Over the
strain window ``[WINDOW[0], WINDOW[1]]`` every run gives its mean ``eta_sp``, ``N1``,
contacts per fiber and largest-cluster fraction (``pyfiberlmp analyze``'s values); the
seeds give each path a Student-t 95% interval, and the paths agree on a quantity when
the Welch 95% interval of their difference holds zero.  The same seeds start both
paths from the same placement, so the per-seed (paired) differences are reported too.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from pyfiberlmp.analysis import replicate_interval  # noqa: E402
from pyfiberlmp.report import analyze_run  # noqa: E402
from pyfiberlmp.scenes import load_scene, run_scene  # noqa: E402

SCENE = Path(__file__).resolve().parent.parent / "inputs" / "floc_helix.toml"
CASES = {
    "floc_helix": {},
    "nL3_40": {"suspension": {"nL3": 40.0}},
    "S_eff_1": {"fibers": {"stiffness": 1.0}},
    "S_eff_10": {"fibers": {"stiffness": 10.0}},
}
SEEDS = (1, 2, 3)
DT_EXPLICIT = 1.0e-4     # half the explicit step 2e-4: the explicit path holds over the window
HALVINGS = 2             # ... or at a quarter or an eighth of it (nL^3 = 40 opens joints at 1e-4)
DT_IMPLICIT = 2.0e-3     # the scenes' shipped step, 10x the explicit 2e-4
WINDOW = (1.0, 5.0)      # strain
QUANTITIES = {"eta_sp": "eta_sp", "N1": "N1 / (eta0 gammadot)", "contacts_per_fiber": "contacts per fiber",
              "largest_cluster_fraction": "largest cluster fraction"}
QUICK = {"suspension": {"box": [1.25, 1.25, 1.25]}}
QUICK_WINDOW = (0.1, 0.3)


def paths(window: tuple[float, float]) -> dict[str, dict]:
    """Scene overrides of the two paths; output often enough for the window's statistics."""
    # whole multiples of both steps: 80 stress rows and 16 dump frames over the window
    every = DT_IMPLICIT * max(1, round((window[1] - window[0]) / 80 / DT_IMPLICIT))
    out = {"output_every": every, "dump_every": 5 * every, "checkpoint_every": 0.0, "strain": window[1]}
    return {"explicit": {"contacts": {"scheme": "explicit", "tol": None}, "run": {**out, "dt": DT_EXPLICIT}},
            "implicit": {"contacts": {"scheme": "implicit", "tol": 1.0e-4}, "run": {**out, "dt": DT_IMPLICIT}}}


def _merged(*tables: dict) -> dict:
    out: dict = {}
    for t in tables:
        for section, values in t.items():
            out.setdefault(section, {}).update(values)
    return out


def one_run(case: str, path: str, seed: int, overrides: dict, window: tuple[float, float], work: Path) -> dict:
    """One seed of one case by one path: its window means, step and wall time, or the error it
    stopped with.  An explicit run stopped by an opened joint is run again at half the step,
    ``HALVINGS`` times at most: the comparison wants the explicit path where it is stable."""
    folder = work / f"{case}-{path}-seed{seed}"
    dt = overrides["run"]["dt"]
    t0 = time.perf_counter()
    for attempt in range(HALVINGS + 1 if path == "explicit" else 1):
        scene = load_scene(SCENE, _merged(CASES[case], overrides, {"suspension": {"seed": seed}, "run": {"dt": dt}}))
        try:
            run_scene(scene, folder, scene_text=SCENE.read_text(), quiet=True, overwrite=True)
            break
        except (RuntimeError, ValueError) as e:
            error = str(e).splitlines()[0]
            if "opened" not in error or attempt == HALVINGS or path != "explicit":
                return {"case": case, "path": path, "seed": seed, "dt": dt, "error": error,
                        "wall_s": time.perf_counter() - t0}
            dt /= 2
    wall = time.perf_counter() - t0
    values = analyze_run(folder, pictures=False, steady_from=window[0]).values
    return {"case": case, "path": path, "seed": seed, "dt": dt, "wall_s": wall,
            **{q: float(values[q][0]) for q in QUANTITIES}}


def welch_half_width(a: np.ndarray, b: np.ndarray, level: float = 0.95) -> float:
    """Half-width of the Welch interval of mean(a) - mean(b) (Welch-Satterthwaite degrees of freedom)."""
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    if va + vb == 0.0:
        return 0.0
    nu = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    return float(stats.t.ppf(0.5 + 0.5 * level, nu) * np.sqrt(va + vb))


def compare(runs: list[dict]) -> list[dict]:
    """Per case and quantity: both paths' intervals over seeds, the difference and its Welch half-width."""
    rows = []
    for case in dict.fromkeys(r["case"] for r in runs):
        done = {p: [r for r in runs if r["case"] == case and r["path"] == p and "error" not in r]
                for p in ("explicit", "implicit")}
        for q in QUANTITIES:
            row = {"case": case, "quantity": q}
            for p, rs in done.items():
                row[p] = replicate_interval([r[q] for r in rs])._asdict()
            if all(len(rs) >= 2 for rs in done.values()):
                a, b = (np.array([r[q] for r in done[p]]) for p in ("implicit", "explicit"))
                row["difference"] = float(a.mean() - b.mean())
                row["half_width"] = welch_half_width(a, b)
                row["agree"] = abs(row["difference"]) <= row["half_width"]
                # the same placements by both paths: the per-seed differences, far tighter
                # while the trajectories have not yet decorrelated
                seeds = sorted({r["seed"] for r in done["explicit"]} & {r["seed"] for r in done["implicit"]})
                d = [next(r[q] for r in done["implicit"] if r["seed"] == s)
                     - next(r[q] for r in done["explicit"] if r["seed"] == s) for s in seeds]
                row["paired"] = replicate_interval(d)._asdict()
            rows.append(row)
    return rows


def _plot(rows: list[dict], path: Path) -> None:
    cases = list(dict.fromkeys(r["case"] for r in rows))
    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(3.2 * len(QUANTITIES), 3.2))
    for ax, q in zip(np.atleast_1d(axes), QUANTITIES):
        for k, p in enumerate(("explicit", "implicit")):
            pts = [(i, r[p]) for i, c in enumerate(cases) for r in rows if r["case"] == c and r["quantity"] == q]
            ax.errorbar([i + 0.15 * (2 * k - 1) for i, _ in pts], [iv["mean"] for _, iv in pts],
                        yerr=[iv["half_width"] for _, iv in pts], fmt="os"[k], capsize=3, label=p)
        ax.set_xticks(range(len(cases)), cases, rotation=30, ha="right", fontsize=8)
        ax.set_title(QUANTITIES[q], fontsize=9)
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _markdown(runs: list[dict], rows: list[dict], window: tuple[float, float], quick: bool) -> str:
    def iv(d: dict) -> str:
        return f"{d['mean']:.4g} +/- {d['half_width']:.2g} (n {d['n']})"

    lines = [f"`inputs/floc_helix.toml` and variants{' (--quick: box 1.25 L)' if quick else ''}, seeds "
             f"{', '.join(map(str, SEEDS))}; explicit contacts at {DT_EXPLICIT:g} (halved where a joint opens: "
             f"the table of runs gives each run's step), implicit at {DT_IMPLICIT:g} strain per step (tol 1e-4); "
             f"means over strain {window[0]:g}-{window[1]:g}. Intervals: Student-t "
             "95% over seeds; the paths agree when the Welch 95% interval of the difference holds zero.", "",
             "| case | quantity | explicit | implicit | difference | Welch half-width | agree | paired difference |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        diff = (f"{r['difference']:.3g} | {r['half_width']:.3g} | {'yes' if r['agree'] else 'NO'} | {iv(r['paired'])}"
                if "agree" in r else "- | - | too few runs | -")
        lines.append(f"| {r['case']} | {r['quantity']} | {iv(r['explicit'])} | {iv(r['implicit'])} | {diff} |")
    lines += ["", "| case | path | seed | dt | wall s | stopped |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['case']} | {r['path']} | {r['seed']} | {r['dt']:g} | {r['wall_s']:.0f} | {r.get('error', '-')} |"
              for r in runs]
    return "\n".join(lines)


def run(outdir: Path, quick: bool = False, cases: list[str] | None = None) -> dict:
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    window = QUICK_WINDOW if quick else WINDOW
    base = QUICK if quick else {}
    # each run's record is kept in OUT/runs: a benchmark stopped part way continues where it was
    kept = outdir / "runs"
    kept.mkdir(exist_ok=True)
    settings = {"window": list(window), "quick": quick, "dt_explicit": DT_EXPLICIT, "dt_implicit": DT_IMPLICIT}
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases or list(CASES):
            for path, overrides in paths(window).items():
                for seed in SEEDS:
                    record = kept / f"{case}-{path}-seed{seed}.json"
                    old = json.loads(record.read_text()) if record.exists() else None
                    if old is not None and old["settings"] == settings:
                        runs.append(old["run"])
                    else:
                        runs.append(one_run(case, path, seed, _merged(base, overrides), window, Path(tmp)))
                        record.write_text(json.dumps({"settings": settings, "run": runs[-1]}))
                    print(f"[floc_agreement] {json.dumps(runs[-1])}", flush=True)
    rows = compare(runs)
    figure = outdir / "floc_agreement.png"
    _plot(rows, figure)
    return {"name": "floc_agreement", "results": {"runs": runs, "comparison": rows, "window": window},
            "markdown": _markdown(runs, rows, window, quick), "figures": [str(figure)]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", type=Path)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--cases", default=None, help=f"comma-separated subset of {', '.join(CASES)}")
    args = p.parse_args(argv)
    r = run(args.out, args.quick, args.cases.split(",") if args.cases else None)
    (args.out / "floc_agreement.json").write_text(json.dumps(r["results"], indent=2, default=float))
    (args.out / "floc_agreement.md").write_text(r["markdown"] + "\n")
    print(r["markdown"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
