"""The flocculation scenes on the explicit contact path, where the driver's explicit step
limits are tested: ``inputs/floc_*.toml`` ship implicit contacts at dt 2e-3; here their
``scheme`` and ``tol`` lines are dropped and ``run.dt`` is the explicit step 2e-4
(docs/model.md section 5.4)."""
from pathlib import Path

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
SHIPPED_DT = "dt = 0.002 "
EXPLICIT_DT = "dt = 0.0002 "
# the contact table's overrides (load_scene: None deletes a key) that give the explicit path
EXPLICIT = {"scheme": None, "tol": None}


def explicit_text(name: str) -> str:
    """``inputs/<name>`` on the explicit path at dt 2e-4."""
    lines = (INPUTS / name).read_text().splitlines(keepends=True)
    text = "".join(ln for ln in lines if not ln.startswith(("scheme = ", "tol = ")))
    assert text.count(SHIPPED_DT) == 1 and len(text) < sum(map(len, lines))
    return text.replace(SHIPPED_DT, EXPLICIT_DT)


def explicit_file(name: str, folder: Path) -> Path:
    """:func:`explicit_text` of ``inputs/<name>`` written to ``folder/<name>``."""
    path = folder / name
    path.write_text(explicit_text(name))
    return path
