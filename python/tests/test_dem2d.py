"""The Python package against the command line it mirrors: the same runs to the bit, the same
messages, the same tables; and what only a library can do (callbacks, threads, Ctrl-C)."""

import json
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import dem2d

from conftest import run_cli

# A few hundred steps of the 500-element scene: a fraction of a second.
SHORT = "3e-4"


def short(engine="reference", t_end=SHORT):
    scene = dem2d.Scene.named("small")
    scene["run.t_end"] = float(t_end)
    scene["run.engine"] = engine
    return scene


def assert_same_columns(ours, theirs):
    assert list(ours) == list(theirs)
    for name in ours:
        assert ours[name].dtype == theirs[name].dtype, name
        assert np.array_equal(ours[name], theirs[name]), name


# Scenes


def test_the_version_is_the_programs(cli):
    shown = run_cli(cli, "--version").stdout
    assert dem2d.__version__ in shown


def test_experiments_are_the_named_ones(cli):
    named = dem2d.experiments()
    assert {"small", "paper-steel", "paper-flat", "paper-fig1"} <= set(named)
    listed = run_cli(cli, "list").stdout
    for name in named:
        assert name in listed


def test_a_named_scene_reads_its_keys():
    scene = dem2d.Scene.named("small")
    assert scene["contact.p_pl"] == 1e9
    assert scene["material.youngs_modulus"] == 2e11
    assert scene["contact"]["law"] == "danylenko_mykulyak"
    with pytest.raises(KeyError):
        scene["contact.nothing"]


def test_set_and_item_assignment_are_set_on_the_command_line():
    scene = dem2d.Scene.named("small")
    scene.set("contact.p_pl", float("inf"))
    assert scene["contact.p_pl"] == float("inf")
    scene["contact.p_pl"] = 4e9
    scene["contact.hertz_constant"] = "textbook"
    scene["record.pairs"] = [[0, 1]]
    assert scene["contact.p_pl"] == 4e9
    assert scene["contact.hertz_constant"] == "textbook"
    assert scene["record.pairs"] == [[0, 1]]
    # The scene is named as its figures name it.
    assert scene.label == "small [contact.p_pl=4e9, contact.hertz_constant=textbook]"


def test_a_bad_key_raises_the_command_lines_message(cli):
    with pytest.raises(ValueError) as raised:
        dem2d.Scene.named("small").set("contact.frction", 0.2)
    printed = run_cli(cli, "run", "small", "--set", "contact.frction=0.2").stderr
    assert f"error: {raised.value}" in printed
    assert "unknown key" in str(raised.value)


def test_a_value_out_of_range_raises_the_range(cli):
    with pytest.raises(ValueError) as raised:
        dem2d.Scene.named("small")["contact.p_pl"] = -1
    assert "contact.p_pl: must be > 0 Pa or inf" in str(raised.value)
    printed = run_cli(cli, "run", "small", "--set", "contact.p_pl=-1").stderr
    assert f"error: {raised.value}" in printed


def test_an_unknown_experiment_raises():
    with pytest.raises(ValueError, match="cannot read the scene"):
        dem2d.Scene.named("no-such-experiment")


def test_a_scene_round_trips_through_toml(tmp_path):
    scene = short()
    again = dem2d.Scene.from_toml(scene.to_toml())
    assert again.hash == scene.hash
    path = tmp_path / "mine.toml"
    path.write_text(scene.to_toml())
    from_file = dem2d.Scene.from_file(path)
    assert from_file.hash == scene.hash
    # The file keeps what the scene was made from.
    assert from_file.label == scene.label == "small [run.t_end=3e-4, run.engine=reference]"


def test_a_copy_is_independent():
    scene = short()
    other = scene.copy()
    other["contact.p_pl"] = 2e9
    assert scene["contact.p_pl"] == 1e9


# Runs


def test_a_run_equals_the_command_lines_to_the_bit(cli, tmp_path):
    out = tmp_path / "cli"
    done = run_cli(
        cli, "run", "small", "--engine", "reference", "--set", f"run.t_end={SHORT}",
        "--quiet", "--out", str(out),
    )
    assert done.returncode == 0, done.stderr
    ours = dem2d.run(short())
    theirs = dem2d.load(out)
    assert_same_columns(ours.timeseries, theirs.timeseries)
    assert ours.summary["scene_hash"] == theirs.summary["scene_hash"]
    assert ours.summary["energies"] == theirs.summary["energies"]


def test_a_run_into_a_folder_loads_back_as_it_ran(tmp_path):
    ran = dem2d.run(short(), out=tmp_path / "run")
    assert ran.folder == tmp_path / "run"
    assert (ran.folder / "deformation.svg").is_file()
    loaded = dem2d.load(ran.folder)
    assert_same_columns(ran.timeseries, loaded.timeseries)
    assert loaded.summary == ran.summary


def test_the_rapier_engine_gives_the_same_bits():
    reference = dem2d.run(short("reference"))
    rapier = dem2d.run(short(), engine="rapier")
    assert rapier.summary["engine"] == "rapier"
    assert_same_columns(reference.timeseries, rapier.timeseries)


def test_a_bad_engine_raises():
    with pytest.raises(ValueError, match="run.engine"):
        dem2d.run(short(), engine="lammps")


def test_the_time_series_as_a_data_frame():
    frame = dem2d.run(short()).to_pandas()
    assert list(frame.columns)[:3] == ["t", "strain", "pressure"]
    assert frame["contacts"].dtype == np.int64
    assert frame["E_total"].iloc[-1] > 0


def test_every_sets_the_recording_interval():
    ran = dem2d.run(short(), every=1e-5)
    times = ran.timeseries["t"]
    # A row every whole number of steps nearest 1e-5 s, and the last at t_end.
    steps = np.diff(times)[:-1]
    assert len(times) == 32 and times[-1] == pytest.approx(3e-4, rel=1e-3)
    assert np.allclose(steps, steps[0]) and steps[0] == pytest.approx(1e-5, rel=0.01)


def test_on_row_sees_every_row():
    seen = []
    ran = dem2d.run(short(), on_row=lambda row: seen.append(row))
    assert len(seen) == len(ran.timeseries["t"])
    assert [r["t"] for r in seen] == list(ran.timeseries["t"])
    assert isinstance(seen[0]["contacts"], int)


def test_on_row_returning_false_stops_the_run_cleanly(tmp_path):
    def until(row):
        return row["t"] < 1e-4

    ran = dem2d.run(short(), out=tmp_path / "run", on_row=until)
    assert ran.stop_reason == "stopped: on_row returned False"
    assert ran.timeseries["t"][-1] >= 1e-4
    assert ran.timeseries["t"][-1] < float(SHORT)
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert written["stop_reason"] == ran.stop_reason


def test_an_exception_in_on_row_stops_the_run_and_is_raised():
    def fails(row):
        if row["t"] > 5e-5:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        dem2d.run(short(), on_row=fails)


def test_an_unstable_run_returns_its_reason():
    scene = short(t_end="1e-3")
    scene["run.max_energy_error"] = 1e-9
    ran = dem2d.run(scene)
    assert ran.stop_reason.startswith("unstable: energy error")
    assert not ran.completed


def test_a_scene_that_records_files_needs_a_folder(tmp_path):
    scene = short()
    scene["record.vtk_interval"] = 1e-4
    with pytest.raises(ValueError, match="record.vtk_interval"):
        dem2d.run(scene)
    ran = dem2d.run(scene, out=tmp_path / "frames")
    assert len(ran.frames) == 4
    assert all(f.elements.is_file() and f.contacts.is_file() and f.box.is_file() for f in ran.frames)
    assert ran.frames[0].time == 0.0


def test_pairs_are_read_when_recorded(tmp_path):
    scene = short()
    scene["record.pairs"] = [[0, 1]]
    ran = dem2d.run(scene, out=tmp_path / "pairs")
    pairs = ran.pairs
    assert set(pairs["i"]) == {0} and set(pairs["j"]) == {1}
    assert "normal_force" in pairs


def test_the_gil_is_released_while_the_run_steps():
    counted = [0]
    running = threading.Event()

    def count():
        running.set()
        while running.is_set():
            counted[0] += 1

    thread = threading.Thread(target=count)
    thread.start()
    running.wait()
    start = counted[0]
    dem2d.run(short(t_end="3e-3"))
    during = counted[0] - start
    running.clear()
    thread.join()
    # The counting thread ran while Rust stepped: a held GIL would have stopped it cold.
    assert during > 10_000, during


def interrupt_once_written(paths):
    """A thread that sends this process SIGINT 0.5 s after every path exists (at most 30 s on):
    a run's files appear when it starts stepping, so the signal finds it running however fast
    the machine is."""

    def interrupt():
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not all(p.exists() for p in paths):
            time.sleep(0.01)
        time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGINT)

    thread = threading.Thread(target=interrupt)
    thread.start()
    return thread


def test_ctrl_c_stops_the_run_cleanly_and_raises_keyboard_interrupt(tmp_path):
    scene = dem2d.Scene.named("paper-steel")
    scene["run.engine"] = "reference"
    out = tmp_path / "interrupted"
    interrupter = interrupt_once_written([out / "timeseries.csv"])
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        dem2d.run(scene, out=out)
    interrupter.join()
    assert time.monotonic() - started < 30
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop_reason"] == "interrupted"
    # Its files are whole: the rows so far read back, and the run resumes from its checkpoint.
    assert len(dem2d.load(out).timeseries["t"]) > 1
    assert (out / "checkpoint.bin").is_file()


def test_ctrl_c_stops_a_sweep_and_its_runs(tmp_path):
    # Runs of many seconds each, interrupted once the first two have started: a fixed delay
    # raced them (on a fast machine the first run had completed after 0.48 s of a 0.5 s timer).
    scene = short(t_end="1")
    out = tmp_path / "s"
    first = ("p_pl=inf-seed1", "p_pl=1e9-seed1")
    interrupter = interrupt_once_written([out / run / "timeseries.csv" for run in first])
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        dem2d.sweep(scene, "contact.p_pl", ["inf", "1e9", "2e9"], jobs=2, out=out)
    interrupter.join()
    assert time.monotonic() - started < 30
    reasons = [
        json.loads((out / run / "summary.json").read_text())["stop_reason"] for run in first
    ]
    assert reasons == ["interrupted", "interrupted"]
    # The interpreter's own handler is left as it was: a second Ctrl-C is Python's to catch.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_resumed_run_equals_the_run_that_never_stopped(tmp_path):
    long = dem2d.run(short(t_end="6e-4"), out=tmp_path / "long")
    dem2d.run(short(t_end=SHORT), out=tmp_path / "short")
    resumed = dem2d.resume(tmp_path / "short", t_end=6e-4)
    assert resumed.completed
    assert_same_columns(resumed.timeseries, long.timeseries)


# Sweeps


def sweep_cli(cli, out):
    done = run_cli(
        cli, "sweep", "small", "--key", "contact.p_pl", "--values", "inf,1e9", "--engine",
        "reference", "--set", f"run.t_end={SHORT}", "--jobs", "2", "--quiet", "--out", str(out),
    )
    assert done.returncode == 0, done.stderr
    return dem2d.load(out)


def test_a_sweep_table_equals_the_command_lines(cli, tmp_path):
    theirs = sweep_cli(cli, tmp_path / "cli")
    ours = dem2d.sweep(short(), "contact.p_pl", [float("inf"), 1e9], jobs=2)
    assert ours.folder is None
    timing = {"wall_seconds", "particle_steps_per_second", "commit"}
    assert list(ours.table) == list(theirs.table)
    for name in ours.table:
        if name not in timing:
            assert np.array_equal(ours.table[name], theirs.table[name]), name
    assert list(ours.table["contact.p_pl"]) == ["inf", "1e9"]
    assert [t["trend"] for t in ours.trends] == [t["trend"] for t in theirs.trends]


def test_a_kept_sweep_loads_back_with_its_runs(tmp_path):
    kept = dem2d.sweep(short(), "contact.p_pl", ["inf", "2e9"], seeds=2, out=tmp_path / "s")
    assert kept.folder == tmp_path / "s"
    assert len(kept.table["packing.seed"]) == 4
    loaded = dem2d.load(kept.folder)
    for name in kept.table:
        assert np.array_equal(kept.table[name], loaded.table[name]), name
    runs = kept.runs()
    assert [r.completed for r in runs] == [True] * 4
    assert kept.to_pandas().shape[0] == 4
    assert (kept.folder / "fig1-deformation.svg").is_file()


def test_a_sweep_of_a_bad_key_raises():
    with pytest.raises(ValueError, match="contact.frction"):
        dem2d.sweep(short(), "contact.frction", [0.1])


def test_load_refuses_a_folder_of_neither(tmp_path):
    with pytest.raises(ValueError, match="neither a run"):
        dem2d.load(tmp_path)


def test_the_frames_read_in_a_real_vtk_reader(tmp_path):
    pyvista = pytest.importorskip("pyvista")
    scene = short()
    scene["record.vtk_interval"] = 1e-4
    ran = dem2d.run(scene, out=tmp_path / "frames")
    last = ran.frames[-1]
    elements, contacts, box = (pyvista.read(p) for p in last[1:])
    assert elements.n_points == 500 and elements.n_cells == 500
    assert set(elements.point_data.keys()) == {"id", "radius", "velocity", "angle", "spin", "force"}
    assert contacts.n_lines > 100
    assert (contacts.cell_data["normal_force"] > 0).all()
    assert list(box.cell_data["plane"]) == [0, 1, 2, 3]
    times = pyvista.PVDReader(ran.folder / "run.pvd").time_values
    assert times == pytest.approx([f.time for f in ran.frames])
