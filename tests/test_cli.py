"""The `wsph` command line: run, resume, scenes, info, --version, a scene's --help, --quiet, the progress
display, what Warp prints."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import wsph
from wsph import cli

ROOT = Path(__file__).absolute().parent.parent
DROP = str(ROOT / "tests" / "scenes" / "drop.py")
SMALL = ["--set", "n=8", "--set", "figures=1", "--t-end", "0.1", "--device", "cpu"]  # outputs at 0, 0.05, 0.1


def wsph_cmd(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "wsph.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def noise_free(stderr: str) -> list:
    """stderr's lines: Warp's start-up lines, its CUDA-driver warning on a machine without a GPU
    included, are not among them (``wsph.runtime.start_warp``), so nothing is filtered here."""
    return stderr.splitlines()


def wsph_on_a_terminal(*args, timeout=300):
    """``python -m wsph.cli ARGS`` with stderr on a pseudo-terminal 120 columns wide (as in an
    interactive shell): (return code, what it wrote to the terminal)."""
    import fcntl
    import pty
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "wsph.cli", *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    chunks = []
    try:
        while True:
            try:
                data = os.read(master, 65536)
            except OSError:  # EIO: the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        proc.wait(timeout=timeout)
    finally:
        os.close(master)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, b"".join(chunks).decode("utf-8", errors="replace")


def test_python_m_wsph_cli_help():
    r = wsph_cmd("--help")
    assert r.returncode == 0
    for word in ("run", "resume", "info"):
        assert word in r.stdout
    r = wsph_cmd("run", "--help")
    assert r.returncode == 0
    for opt in ("--set", "--device", "--out", "--t-end", "--quiet", "--overwrite", "--order-seed"):
        assert opt in r.stdout


def test_console_script_is_installed():
    exe = Path(sys.executable).parent / "wsph"
    if not exe.exists():
        pytest.skip("no wsph console script next to this python (not an installed environment)")
    r = subprocess.run([str(exe), "info"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.startswith(f"wsph {wsph.__version__}")


def test_info_prints_versions_and_the_cpu_device():
    import numpy as np
    import warp as wp

    r = wsph_cmd("info")
    assert r.returncode == 0, r.stderr
    first = r.stdout.splitlines()[0]
    assert first == (f"wsph {wsph.__version__}  warp {wp.__version__}  numpy {np.__version__}  "
                     f"python {sys.version.split()[0]}")
    for mod in ("pxr", "pyvista", "matplotlib", "tqdm"):
        assert re.search(rf"^  {mod}: \S+", r.stdout, re.M), r.stdout
    assert re.search(r"^  device cpu: ", r.stdout, re.M), r.stdout
    assert "initialized" not in r.stdout  # Warp's start-up banner is silenced


def test_quiet_prints_one_line_per_output_and_no_progress_bar(tmp_path):
    out = tmp_path / "q"
    r = wsph_cmd("run", DROP, *SMALL, "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    lines = noise_free(r.stderr)
    assert len(lines) == 3, lines  # t = 0, 0.05, 0.1
    for line, t in zip(lines, ("0.0000", "0.0500", "0.1000")):
        assert re.fullmatch(rf"t = {t} s  steps \d+  dt \S+ s  mass \S+ kg", line), line
    assert "steps/s" not in r.stderr and "%|" not in r.stderr and "\r" not in r.stderr
    # stdout: the summary only (no Warp module-load lines)
    assert r.stdout.splitlines() == [
        f"done: t = 0.1000 s, {json.loads((out / 'log.jsonl').read_text().splitlines()[-1])['steps']} steps, "
        f"208 particles on cpu",
        f"outputs in {out}/: config.json log.jsonl vtk/particles.pvd particles.usd figures/ checkpoints/"]  # no solids


def test_progress_bar_shows_time_rate_and_eta(tmp_path):
    """On a terminal: the tqdm bar, redrawn in place."""
    rc, err = wsph_on_a_terminal("run", DROP, *SMALL, "--out", str(tmp_path / "p"))
    assert rc == 0, err
    frames = [f for f in re.split(r"[\r\n]", err) if f.startswith("test_drop:")]
    assert frames, err
    last = frames[-1]
    assert "100%" in last and "t = 0.100/0.100 s" in last  # simulated time
    assert re.search(r"\d+ steps, \d+ steps/s", last)  # steps per second
    assert re.search(r"ETA \d\d:\d\d", last)  # time left
    assert not any(line.startswith("t = ") for line in err.splitlines())  # no --quiet lines


def test_progress_off_a_terminal_is_one_line_per_output_time(tmp_path):
    """stderr not a terminal (a log file, a batch job): no bar and no carriage returns, one line
    per output time with the rate, the elapsed time and the time left."""
    r = wsph_cmd("run", DROP, *SMALL, "--out", str(tmp_path / "l"))
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr and "%|" not in r.stderr
    lines = noise_free(r.stderr)
    assert len(lines) == 3, lines  # t = 0, 0.05, 0.1
    for line, t in zip(lines, ("0.0000", "0.0500", "0.1000")):
        assert re.fullmatch(rf"t = {t} s  steps \d+  dt \S+ s  mass \S+ kg  \d+ steps/s  elapsed \d\d:\d\d"
                            rf"  ETA (\d\d:\d\d|\?)", line), line
    assert lines[-1].endswith("ETA 00:00")


def test_progress_display_lines_and_eta():
    """The line of an output time: with ``quiet`` the log's numbers only; else the rate and the
    time left at the rate so far (half the span done in 30 s: 30 s left)."""
    from wsph.simulation import Progress

    rec = {"t": 0.5, "steps": 100, "dt": 0.005, "mass": 12.5}
    p = Progress(t=0.5, t_start=0.0, t_end=1.0, steps=100, steps_start=0, wall_s=30.0, record=rec)
    assert cli.ProgressDisplay("x", quiet=True).line(p) == "t = 0.5000 s  steps 100  dt 0.005 s  mass 12.5 kg"
    assert cli.ProgressDisplay("x", terminal=False).line(p) == \
        "t = 0.5000 s  steps 100  dt 0.005 s  mass 12.5 kg  3 steps/s  elapsed 00:30  ETA 00:30"
    assert cli._duration(3725.0) == "1:02:05"


def test_version():
    r = wsph_cmd("--version")
    assert r.returncode == 0 and r.stdout == f"wsph {wsph.__version__}\n"


def test_scenes_lists_the_scenes_that_come_with_wsph(capsys):
    """``wsph scenes``: one line per scene of scenes/, its name and its docstring's first line."""
    assert cli.main(["scenes"]) == 0
    out = capsys.readouterr().out.splitlines()
    names = sorted(p.stem for p in (ROOT / "scenes").glob("*.py"))
    assert [line.split()[0] for line in out[:-1]] == names
    tank = next(line for line in out if line.startswith("still_tank "))
    assert tank.split(None, 1)[1] == "A tank of still water: the hydrostatic check of the wall model " \
                                      "(docs/design.md, \"Ghosts\"; Antuono et al. 2012)."
    assert str(ROOT / "scenes") in out[-1]


def run_help(capsys, *args) -> str:
    with pytest.raises(SystemExit) as e:
        cli.main(["run", *args])
    assert e.value.code == 0
    return capsys.readouterr().out


def test_run_scene_help_lists_the_parameters(capsys):
    """``wsph run SCENE --help``: each keyword argument of the scene's build() with its default and
    what the docstring says of it; a parameter the docstring does not name, with its default only."""
    out = run_help(capsys, "still_tank", "--help")
    assert "--set NAME=VALUE" in out and "--device" in out  # the options are still there
    assert "scene still_tank: A tank of still water" in out
    rows = {line.split(" = ")[0].strip(): line for line in out.splitlines() if re.match(r"  \w+ = ", line)}
    assert list(rows) == ["L", "H", "dx", "diffusion", "t_end", "output_every", "probe_every"]
    assert re.fullmatch(r"  L = 0\.5 +\[m\] tank length", rows["L"])
    assert re.fullmatch(r"  dx = 0\.01 +\[m\] particle spacing \(walls on multiples of dx\)", rows["dx"])
    assert re.fullmatch(r"  diffusion = 'hybrid' +density diffusion: .*", rows["diffusion"])
    # the help option anywhere, options with values before the scene; the test drop has no notes
    out = run_help(capsys, "--help", "--set", "n=4", DROP)
    rows = [line for line in out.splitlines() if re.match(r"  \w+ = ", line)]
    assert rows[0] == "  n = 10" and "  box = 3.0" in rows
    # no scene: how to get a scene's parameters
    assert "`wsph run SCENE --help`" in " ".join(run_help(capsys, "--help").split())
    out = run_help(capsys, "no_such_scene", "--help")
    assert "scene file not found" in out and "still_tank" in out


def test_parameter_notes_from_the_docstring_prose():
    from wsph.scene import parameter_notes

    def build(dx=None, h1=0.3, h2=0.2, tank_length=6.0, tank_height=8.0, deck_x=2.0, deck_y=1.0, every=0.1,
              probe_every=0.01, mode="a", t_end=1.0, other=3):
        """dx [m] (default s/4, or 0.01), h1/h2 [m] left/right levels; tank_length and tank_height in
        units of a, deck_* [m] the deck, every, probe_every [s] intervals, mode "a" or "b", the
        mode's words. The second sentence names other [m] and is not read.

        Nor is this paragraph: other."""

    notes = parameter_notes(build)
    assert notes == {
        "dx": "[m] (default s/4, or 0.01)", "h1": "[m] left/right levels", "h2": "[m] left/right levels",
        "tank_length": "in units of a", "tank_height": "in units of a", "deck_x": "[m] the deck",
        "deck_y": "[m] the deck", "every": "[s] intervals", "probe_every": "[s] intervals",
        "mode": "\"a\" or \"b\", the mode's words",
        "t_end": "[s] simulated end time (--t-end sets it too)",  # wsph.scene.COMMON_PARAMETER_NOTES
    }


def test_a_scene_that_comes_with_wsph_runs_by_name(tmp_path, capsys):
    """``wsph run still_tank`` is ``wsph run scenes/still_tank.py``; a path into a folder is a path."""
    out = tmp_path / "tank"
    assert cli.main(["run", "still_tank", "--set", "dx=0.05", "--t-end", "0.02", "--device", "cpu",
                     "--out", str(out), "--quiet"]) == 0
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["scene"] == str(ROOT / "scenes" / "still_tank.py") and cfg["params"]["dx"] == 0.05
    assert (out / "scene.py").read_bytes() == (ROOT / "scenes" / "still_tank.py").read_bytes()
    assert wsph.load_scene("still_tank.py", dx=0.05).name == "still_tank"
    capsys.readouterr()
    assert cli.main(["run", str(tmp_path / "still_tank"), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wsph: error: scene file not found:") and "wave_flume" in err


def _cuda_here() -> bool:
    import warp as wp

    from wsph.runtime import start_warp

    start_warp()  # without its driver warning in the test's output
    return wp.is_cuda_available()


needs_no_cuda = pytest.mark.skipif(_cuda_here(), reason="checks what wsph says on a machine without CUDA")


@needs_no_cuda
def test_no_cuda_driver_warning_unless_cuda_is_asked_for(tmp_path):
    """Without a GPU, a run on the default device (the CPU here) and ``wsph info`` print nothing of
    Warp's: neither its CUDA-driver warning nor its banner."""
    r = wsph_cmd("run", DROP, "--set", "n=6", "--set", "figures=0", "--t-end", "0.05", "--out", str(tmp_path / "d"),
                 "--quiet")
    assert r.returncode == 0, r.stderr
    assert "Warp" not in r.stderr and "CUDA" not in r.stderr, r.stderr
    assert r.stdout.splitlines()[0].endswith("particles on cpu")
    r = wsph_cmd("info")
    assert r.returncode == 0 and r.stderr == ""
    assert "  cuda: none (Could not find or load the NVIDIA CUDA driver)" in r.stdout.splitlines()


@needs_no_cuda
@pytest.mark.parametrize("device", ["cuda", "cuda:0"])
def test_cuda_asked_for_without_cuda_is_one_error_line(tmp_path, device):
    r = wsph_cmd("run", DROP, "--device", device, "--out", str(tmp_path / "c"))
    assert r.returncode == 2
    assert r.stderr.splitlines() == [f"wsph: error: device '{device}': no CUDA device here (Warp: Could not find "
                                     f"or load the NVIDIA CUDA driver); use --device cpu (in Python: device=\"cpu\")"]
    assert r.stdout == "" and not (tmp_path / "c").exists()


def test_run_and_resume_in_process(tmp_path, capsys):
    out = str(tmp_path / "r")
    assert cli.main(["run", DROP, *SMALL, "--out", out, "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith("done: t = 0.1000 s")
    cfg = json.loads(open(os.path.join(out, "config.json")).read())
    assert cfg["command"] == ["wsph", "run", DROP, *SMALL, "--out", out, "--quiet"]
    assert cli.main(["resume", out, "--t-end", "0.2", "--quiet"]) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith("done: t = 0.2000 s")
    assert [line.split()[2] for line in cap.err.splitlines() if line.startswith("t = ")] == ["0.1500", "0.2000"]
    recs = [json.loads(line) for line in open(os.path.join(out, "log.jsonl"))]
    assert [r["t"] for r in recs] == pytest.approx([0.0, 0.05, 0.1, 0.15, 0.2])
    assert json.loads(open(os.path.join(out, "config.json")).read())["t_end"] == 0.2
    # resuming a finished run to its own end does nothing and succeeds
    assert cli.main(["resume", out, "--quiet"]) == 0
    assert len(open(os.path.join(out, "log.jsonl")).readlines()) == 5


def test_order_seed_is_recorded_and_the_result_is_in_id_order(tmp_path, capsys):
    """``--order-seed`` shuffles the particles in memory (docs/design.md, "Summation order"): the
    run folder records the seed, and its particle output is in id order like an unseeded run's,
    the same to float32 rounding (the drop is smooth: within 16 ulp of its scales)."""
    plain, seeded = str(tmp_path / "plain"), str(tmp_path / "seeded")
    assert cli.main(["run", DROP, *SMALL, "--out", plain, "--quiet"]) == 0
    assert cli.main(["run", DROP, *SMALL, "--out", seeded, "--quiet", "--order-seed", "5"]) == 0
    with open(os.path.join(seeded, "config.json")) as f:
        assert json.load(f)["order_seed"] == 5
    with open(os.path.join(plain, "config.json")) as f:
        assert json.load(f)["order_seed"] is None
    from wsph.run_folder import RunFolder

    a, _ = RunFolder(plain).load_checkpoint()
    b, _ = RunFolder(seeded).load_checkpoint()
    order_a, order_b = np.argsort(a["ids"]), np.argsort(b["ids"])
    assert not np.array_equal(a["ids"], b["ids"])  # another order in memory
    assert np.abs(a["x"][order_a] - b["x"][order_b]).max() <= 16 * 2.0**-23 * 1.0  # R0 = 1 m


def test_overwrite(tmp_path, capsys):
    out = str(tmp_path / "o")
    assert cli.main(["run", DROP, *SMALL, "--out", out, "--quiet"]) == 0
    assert cli.main(["run", DROP, *SMALL, "--out", out, "--quiet"]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert cli.main(["run", DROP, "--set", "n=10", "--set", "figures=0", "--t-end", "0.05", "--device", "cpu",
                     "--out", out, "--quiet", "--overwrite"]) == 0
    cfg = json.loads(open(os.path.join(out, "config.json")).read())
    assert cfg["params"]["n"] == 10 and cfg["particles"] == 316
    assert len(open(os.path.join(out, "log.jsonl")).readlines()) == 2
    assert os.listdir(os.path.join(out, "figures")) == []
    assert sorted(os.listdir(os.path.join(out, "vtk"))) == ["particles.pvd", "particles_000000.vtp",
                                                            "particles_000001.vtp"]


def test_default_run_folder_is_runs_scene_name(tmp_path):
    """Without --out the run goes to runs/<scene name> under the current folder."""
    scene = tmp_path / "my_scene.py"
    shutil.copy(DROP, scene)
    r = subprocess.run([sys.executable, "-m", "wsph.cli", "run", str(scene), *SMALL, "--quiet"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "runs" / "test_drop" / "config.json").is_file()


def test_ctrl_c_stops_with_130_and_says_how_to_resume(tmp_path):
    import glob
    import signal
    import time

    out = tmp_path / "int"
    # n = 20 makes the run long enough (~10 s) that a loaded machine still interrupts it mid-run
    proc = subprocess.Popen([sys.executable, "-m", "wsph.cli", "run", DROP, "--set", "n=20", "--set", "t_end=2.0",
                             "--set", "box=6", "--set", "checkpoint_every=0.1", "--set", "figures=0",
                             "--device", "cpu", "--out", str(out), "--quiet"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            # a shell running the suite in the background (`make test &`) passes SIGINT
                            # down as ignored; the run under test must see it as a terminal would
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.time() + 120
        while time.time() < deadline and proc.poll() is None:
            if any(not c.endswith("_0000000000.npz") for c in glob.glob(str(out / "checkpoints" / "*.npz"))):
                break
            time.sleep(0.005)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert re.search(rf"wsph: interrupted at t = \S+ s; continue with: wsph resume {re.escape(str(out))}", err), err
    assert cli.main(["resume", str(out), "--quiet"]) == 0
    assert json.loads((out / "log.jsonl").read_text().splitlines()[-1])["t"] == pytest.approx(2.0)


def test_set_converts_numbers_for_parameters_that_default_to_none():
    """--set dx=0.02 on a scene whose dx defaults to None (the scene's own rule) gives the number,
    as the scene docstrings show (`wsph run scenes/horizontal_deck.py --set dx=0.02`)."""
    from wsph.scene import parse_value

    assert parse_value("dx", "0.02", None) == 0.02 and isinstance(parse_value("dx", "0.02", None), float)
    assert parse_value("c0", "31", None) == 31.0
    assert parse_value("label", "left", None) == "left"
    deck = Path(__file__).resolve().parents[1] / "scenes" / "horizontal_deck.py"
    sc = wsph.load_scene(str(deck), _strings={"dx": "0.03", "deck_thickness": "0.12", "L": "3.0"})
    assert sc.dx == pytest.approx(0.03)
