"""Runs shared by driver tests in several files: each is run once per session (and per
xdist worker) and only read by the tests; a test that changes a folder copies it first."""
import pytest

from pyfiberlmp import demo
from pyfiberlmp.cli import main

# the demo scene to strain 1 with a dump every 0.1 and no checkpoints: 500 steps, ten frames
SHORT_DEMO = (demo.DEMO_SCENE.replace("strain = 30.0", "strain = 1.0").replace("dump_every = 1.0", "dump_every = 0.1")
              .replace("checkpoint_every = 10.0", "checkpoint_every = 0.0"))


@pytest.fixture(scope="session")
def short_demo(tmp_path_factory):
    """The folder of ``pyfiberlmp demo`` run with the demo scene shortened (SHORT_DEMO)."""
    assert SHORT_DEMO.count("strain = 1.0") == 1 and "dump_every = 0.1" in SHORT_DEMO
    out = tmp_path_factory.mktemp("demo") / "demo"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(demo, "DEMO_SCENE", SHORT_DEMO)
        assert main(["demo", "--out", str(out)]) == 0
    return out
