"""1 against 3 ranks on the short ghost shell (tests/styles/test_ghost_cutoff.py's scene).

``run(outdir, quick)``: two helical fibers sheared across rank and periodic boundaries with
a ghost cutoff of a fifth of their length, on one rank and on 3 (slabs along x, each
fiber over two or three subdomains, a slab's two neighbours distinct): the test's own
check (same steps to 1e-10, the ghost shell of the joints' partners, segments gathered
across ranks).  A benchmark and not a test: 3 ranks on this 2-core machine take ~5 s.
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "styles")]
from test_ghost_cutoff import check_ranks_agree, sheared_runs  # noqa: E402


def run(outdir: Path, quick: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out, logs = sheared_runs(Path(tmp), (3,))
    check_ranks_agree(out, logs)    # raises on a disagreement
    diff = float(np.abs(out[1] - out[3]).max())
    md = ("## 1 against 3 ranks, short ghost shell\n\n"
          f"Two sheared helical fibers, 40 steps: largest difference of the final dumps "
          f"between 1 and 3 ranks {diff:.3g} (check: 1e-10).\n")
    return {"name": "ranks", "results": {"max_difference_1_vs_3_ranks": diff}, "markdown": md, "figures": []}


if __name__ == "__main__":
    print(run(Path(sys.argv[1] if len(sys.argv) > 1 else "bench_out"))["markdown"])
