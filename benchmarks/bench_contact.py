"""Cost of pair_style fiber/contact.

``run(outdir, quick)`` places random straight single-segment fibers in a periodic box and
times force evaluations (no integration, fixed positions) of
- pair lj/cut with the same cutoff, hence the same neighbor count (reference kernel),
- fiber/contact frictionless (normal law only, no history),
- fiber/contact with friction (tangential spring, history lookup and rewrite).
Reported: time per step, per neighbor pair and per contact.  Both styles use a half
neighbor list (fiber/contact's with newton off: a pair with a ghost is evaluated by
both owners).

Then the same comparison on the atoms of ``inputs/floc_helix.toml`` (800 helical
segments, friction): the Pair section's CPU time of explicit steps of the scene with
fiber/contact and with lj/cut at the same cutoff, alternating (bench_dense._pair_cost).
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import pyfiberlmp
from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Contacts
from pyfiberlmp.fibers import straight

sys.path.insert(0, str(Path(__file__).resolve().parent))    # the floc_helix deck and its pair cost
from bench_dense import _pair_cost, _scene_commands  # noqa: E402

L, B = 1.0, 0.1
F0, ALPHA, HCUT = 10.0, 20.0, 0.3


def _lammps(data: Path, pair: list[str]):
    lmp = pyfiberlmp.lammps_instance()
    for c in ["units lj", "atom_style bpm/sphere", "boundary p p p", "newton on", "comm_modify vel yes",
              "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes",
              f"read_data {data} fix Segments NULL Segments", "neighbor 0.1 bin", *pair]:
        lmp.command(c)
    return lmp


def _time(lmp, steps: int) -> float:
    lmp.command("run 0 post no")
    t0 = time.perf_counter()
    lmp.command(f"run {steps} pre no post no")
    return (time.perf_counter() - t0) / steps


def run(outdir: Path, quick: bool = False) -> dict:
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    n, steps = (2000, 5) if quick else (20000, 20)
    rng = np.random.default_rng(0)
    side = (n * 2 * L * np.pi * B**2 / 0.05) ** (1 / 3)    # volume fraction 0.05
    rot = Rotation.random(n, random_state=rng)
    fibers = [straight(1, L, B, direction=rot[k].apply([0, 0, 1]), centre=rng.uniform(0, side, 3))
              for k in range(n)]
    with tempfile.TemporaryDirectory() as tmp:
        data = write_data(Path(tmp) / "bench.data", fibers, Box((0, 0, 0), (side, side, side)))
        cut = 2 * L + 2 * B + HCUT
        cases = {
            "lj/cut": [f"pair_style lj/cut {cut}", "pair_coeff * * 1.0 0.1"],
            "fiber/contact frictionless": Contacts(F0, ALPHA, HCUT).commands(),
            "fiber/contact friction": Contacts(F0, ALPHA, HCUT, mu_s=0.5, mu_k=0.3, kt=50.0).commands(),
        }
        results = {}
        for name, pair in cases.items():
            lmp = _lammps(data, pair + ["compute nc all fiber/contacts/atom"] if "fiber" in name else pair)
            quat = lmp.numpy.extract_atom("quat")
            ids = np.asarray(lmp.numpy.extract_atom("id"))[:n]
            quat[:n] = rot[ids - 1].as_quat(scalar_first=True)
            per_step = _time(lmp, steps)
            # neighbor pairs within the cutoff (lj/cut's half list counts each once)
            lmp.command("compute np all coord/atom cutoff " + repr(cut))
            lmp.command("run 0 post no")
            pairs = float(np.asarray(lmp.numpy.extract_compute("np", 1, 1))[:n].sum()) / 2
            row = {"seconds_per_step": per_step, "pairs": pairs, "seconds_per_pair": per_step / pairs}
            if "fiber" in name:
                contacts = float(np.asarray(lmp.numpy.extract_compute("nc", 1, 1))[:n].sum()) / 2
                row.update(contacts=contacts, seconds_per_contact=per_step / max(contacts, 1.0))
            results[name] = row
            lmp.close()
    ref = results["lj/cut"]["seconds_per_pair"]
    for row in results.values():
        row["relative_to_lj_cut"] = row["seconds_per_pair"] / ref

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3))
    names = list(results)
    ax.bar(names, [results[k]["seconds_per_pair"] * 1e9 for k in names])
    ax.set_ylabel("ns per neighbor pair per step")
    ax.set_title(f"{n} segments, volume fraction 0.05")
    ax.tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    png = outdir / "contact_cost.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)

    with tempfile.TemporaryDirectory() as tmp:
        base, scene = _scene_commands(Path(tmp))
        floc = _pair_cost(Path(tmp), base, scene.run.dt, scene.pair_cutoff, 300 if quick else 1000, 2 if quick else 3)
    results["floc_helix"] = floc

    lines = ["## Contact pair style cost", "",
             f"{n} random straight segments (l = {L}, b = {B}), volume fraction 0.05, one rank, "
             f"{steps} force evaluations at fixed positions; lj/cut at the same cutoff (same neighbor pairs).", "",
             "| style | s/step | neighbor pairs | ns/pair | vs lj/cut | contacts |", "|---|---|---|---|---|---|"]
    for k, r in results.items():
        if k == "floc_helix":
            continue
        lines.append(f"| {k} | {r['seconds_per_step']:.3g} | {r['pairs']:.0f} | {r['seconds_per_pair'] * 1e9:.1f} | "
                     f"{r['relative_to_lj_cut']:.2f} | {r.get('contacts', float('nan')):.0f} |")
    if "error" in floc:
        lines += ["", f"floc_helix: {floc['error']}"]
    else:
        fc, lj = floc["fiber/contact"], floc["lj/cut"]
        lines += ["", f"On the atoms of `floc_helix` ({scene.n_segments} segments, friction mu_s = {scene.contacts.mu_s:g}, "
                  f"{fc['neighbor_pairs']:.0f} pairs within the cutoff {scene.pair_cutoff:.4g}): the Pair section of "
                  "explicit steps of the scene, CPU time (wall x the section's % CPU, `timer full`), least of the "
                  "runs, the two styles alternating:", "",
                  "| style | ns/pair CPU | ns/pair wall | vs lj/cut (CPU) |", "|---|---|---|---|",
                  f"| fiber/contact | {fc['ns_per_pair_cpu']:.1f} | {fc['ns_per_pair']:.1f} | {floc['ratio_cpu']:.2f} |",
                  f"| lj/cut | {lj['ns_per_pair_cpu']:.1f} | {lj['ns_per_pair']:.1f} | 1 |"]
    return {"name": "contact", "results": results, "markdown": "\n".join(lines) + "\n", "figures": [str(png)]}


if __name__ == "__main__":
    import json
    out = run(Path(sys.argv[1] if len(sys.argv) > 1 else "bench_out"), quick="--quick" in sys.argv)
    print(out["markdown"])
    print(json.dumps(out["results"], indent=1))
