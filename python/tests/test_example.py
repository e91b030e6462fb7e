"""examples/python/plot_forces.py runs headless and writes its figure."""

import os
import subprocess
import sys

from conftest import ROOT


def test_plot_forces_writes_the_figure(all_types_log, tmp_path):
    out = tmp_path / "forces.png"
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.path.join(ROOT, "python"))
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "python",
                                                     "plot_forces.py"), all_types_log,
                        str(out)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10000
