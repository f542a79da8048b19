"""Two-fiber scene against n_seg (the times should change by < 2 % and the angles by
< 0.5 deg from n_seg 10 to 20): slip time, departure time and angle for drag fiber and
drag segment, inputs/two_fiber_contact.toml with mu_s = mu_k = 0.38 (the friction of the
case that convergence is asked for).  Usage:
    python benchmarks/bench_two_fiber_convergence.py [OUT_DIR] [n_seg ...]
Writes OUT_DIR/two_fiber_convergence.md."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from pyfiberlmp.scenes import load_scene, run_scene

INPUT = Path(__file__).resolve().parents[1] / "inputs" / "two_fiber_contact.toml"


def main(out: Path, n_segs: list[int]) -> None:
    rows = ["| drag | n_seg | slip time s | departure time s | slip angle deg | departure angle deg | margin | wall s |",
            "|---|---|---|---|---|---|---|---|"]
    for drag in ("fiber", "segment"):
        for n in n_segs:
            if drag == "segment" and 3e-3 / n <= 80e-6:
                continue
            scene = load_scene(INPUT, {"fibers": {"n_seg": n}, "fluid": {"drag": drag},
                                       "contact": {"mu_s": 0.38, "mu_k": 0.38}, "run": {"time": 200.0}})
            with tempfile.TemporaryDirectory() as tmp:
                r = run_scene(scene, Path(tmp) / "o", quiet=True)
            fmt = lambda v: "-" if v is None else f"{v:.4g}"    # noqa: E731
            rows.append(f"| {drag} | {n} | {fmt(r['slip_time'])} | {fmt(r['departure_time'])} | "
                        f"{fmt(r['slip_angle_deg'])} | {fmt(r['departure_angle_deg'])} | "
                        f"{r['stability_margin']:.2g} | {r['wall_seconds']:.1f} |")
            print(rows[-1], flush=True)
    out.mkdir(parents=True, exist_ok=True)
    (out / "two_fiber_convergence.md").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("bench-results")
    main(out, [int(a) for a in sys.argv[2:]] or [5, 10, 20, 30, 40, 50])
