"""Overtopping (``Scene.overtopping``): the volume per metre crossing a vertical line above a crest,
against streams of known speed and thickness, as probes/overtopping.csv and in the log."""
import json
import os

import numpy as np
import pytest

import wsph
from wsph.output import read_probe_csv
from wsph.simulation import Simulation


STREAMS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes", "streams.py")


def streams(**kw):
    return wsph.load_scene(STREAMS, **kw)


def test_volume_of_a_uniform_stream(tmp_path):
    """The probe times are multiples of dx / U, so each one more column of particles (dx^2 each)
    has crossed x = 0.3: V(t) = U t d exactly, d the thickness above the crest that crosses
    (+0.03 m the lower layer's three rows, -0.05 m the upper layer going -x), to float32
    (positions: 1e-7 m of a column's arrival dx / U); the far line reads 0. The same series is
    probes/overtopping.csv, and the log's last record holds the totals."""
    U, dx, t_end = 0.5, 0.01, 0.2
    sim = Simulation(streams(dx=dx, U=U, t_end=t_end), device="cpu", out=tmp_path / "run")
    sim.run()
    o = sim.probes()["overtopping"]
    t = o["t"]
    assert len(t) == 11
    np.testing.assert_allclose(o["both"], U * t * (0.03 - 0.05), atol=1e-3 * dx * dx)
    np.testing.assert_allclose(o["upper"], -U * t * 0.05, atol=1e-3 * dx * dx)
    assert np.all(o["far"] == 0.0)
    names, tc, vals = read_probe_csv(str(tmp_path / "run" / "probes" / "overtopping.csv"))
    assert names == ["both", "upper", "far"]
    np.testing.assert_allclose(vals[:, 0], o["both"], rtol=1e-6, atol=1e-12)
    last = json.loads((tmp_path / "run" / "log.jsonl").read_text().splitlines()[-1])
    assert last["probes"]["overtopping"]["upper"] == pytest.approx(-U * t_end * 0.05, abs=1e-3 * dx * dx)
    cfg = json.loads((tmp_path / "run" / "config.json").read_text())
    assert cfg["measurements"]["units"]["overtopping"] == "m^3/m"
    assert cfg["measurements"]["overtopping"][0] == {"name": "both", "x": 0.3, "z_crest": 0.12}


def test_overtopping_line_outside_the_domain_is_an_input_error():
    sc = streams()
    sc.overtopping("out", 5.0, 0.1)
    sc.set_domain(-1, 1, -1, 1)
    with pytest.raises(wsph.InputError, match="overtopping line 'out'"):
        sc.validate()
    with pytest.raises(wsph.InputError):
        streams().overtopping("both", 0.2, 0.1)  # the name is taken


def test_resume_continues_the_count(tmp_path):
    """A run stopped at t = 0.1 s (a checkpoint at an output time, which is a probe time) and
    resumed to 0.2 s records the overtopping series of the run that went through."""
    whole = Simulation(streams(), device="cpu")
    whole.run()
    part = Simulation(streams(t_end=0.1), device="cpu", out=tmp_path / "run")
    part.run()
    resumed = Simulation.resume(tmp_path / "run", t_end=0.2)
    resumed.run()
    a, b = whole.probes()["overtopping"], resumed.probes()["overtopping"]
    np.testing.assert_array_equal(a["t"], b["t"])
    np.testing.assert_allclose(b["both"], a["both"], rtol=0, atol=1e-12)
