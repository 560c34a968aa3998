"""The Python module against the CLI on the shipped cases: same numbers (the CLI's CSV and
summary.json are the independent reading of the same computation), errors with the CLI's
messages, documented shapes and dtypes, progress callbacks and a released GIL."""
import csv
import json
import math
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import dfcont

SOURCE = os.environ.get("DFCONT_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("DFCONT_CLI", "dfcont")


def case(name):
    return os.path.join(SOURCE, "cases", name + ".ini")


def cli(args, tmp_path, check=True):
    p = subprocess.run([CLI] + args + ["--quiet"], capture_output=True, text=True, cwd=tmp_path)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def read_csv(path):
    """branch.csv as columns: text cells as str, the rest as float (empty -> NaN)."""
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    out = {}
    for k, name in enumerate(head):
        cells = [r[k] for r in body]
        out[name] = cells if name == "label" else np.array([float(c) if c else math.nan for c in cells])
    return out


def assert_same_record(rec, out_dir, table):
    """A Record equals the CLI's files: every column to 12 digits, every result."""
    want = read_csv(os.path.join(out_dir, table + ".csv"))
    got = rec.columns
    assert list(got) == list(want)
    for name, col in want.items():
        if name == "label":
            assert list(got[name]) == col
        else:
            np.testing.assert_allclose(got[name], col, rtol=1e-12, atol=0, equal_nan=True, err_msg=name)
    summary = json.load(open(os.path.join(out_dir, "summary.json")))
    for name, r in summary["results"].items():
        if r["value"] is None:
            assert rec.results[name] is None, name
        else:
            assert rec.results[name] == pytest.approx(r["value"], rel=1e-12), name
        assert rec.result_units[name] == r.get("unit", "")
    assert [b["stop_reason"] for b in rec.branches] == [b["stop_reason"] for b in summary["branches"]]
    assert len(rec.special_points) == len(summary["special_points"])


def test_hunting_equals_the_cli(tmp_path):
    out = tmp_path / "h"
    cli(["hunting", case("wheelset_deadband"), "--out", str(out)], tmp_path)
    rec = dfcont.Case(case("wheelset_deadband")).hunting()
    assert_same_record(rec, out, "branch")
    # Table 2-1: the nonlinear critical speed is the lowest fold, above the linear one.
    assert rec.results["nonlinear_critical_speed"] > rec.results["linear_critical_speed"]


def test_overrides_equal_the_cli_set(tmp_path):
    out = tmp_path / "h"
    cli(["hunting", case("wheelset_deadband"), "--set", "F0y=500", "--out", str(out)], tmp_path)
    assert_same_record(dfcont.Case(case("wheelset_deadband"), set={"F0y": 500}).hunting(), out, "branch")
    assert_same_record(dfcont.Case(case("wheelset_deadband"), set=["F0y=500"]).hunting(), out, "branch")


def test_forced_and_harmonic_balance_equal_the_cli(tmp_path):
    out = tmp_path / "f"
    cli(["forced", case("duffing_hardening"), "--out", str(out)], tmp_path)
    c = dfcont.Case(case("duffing_hardening"))
    assert_same_record(c.forced(), out, "branch")
    out3 = tmp_path / "f3"
    cli(["forced", case("duffing_hardening"), "--harmonics", "3", "--out", str(out3)], tmp_path)
    hb = c.forced(harmonics=3)
    assert_same_record(hb, out3, "branch")
    assert "h3_x" in hb.columns or any(k.startswith("h3_") for k in hb.columns)


def test_jump_curve_equals_the_cli(tmp_path):
    out = tmp_path / "j"
    cli(["forced", case("duffing_hardening"), "--two-parameter", "--out", str(out)], tmp_path)
    assert_same_record(dfcont.Case(case("duffing_hardening")).jump_curve(), out, "folds")


def test_optimize_equals_the_cli(tmp_path):
    out = tmp_path / "o"
    args = ["--vary", "K_psi=[50000,300000]", "--constraint", "frequency_hz <= 3"]
    cli(["optimize", case("wheelset_deadband")] + args + ["--out", str(out)], tmp_path)
    c = dfcont.Case(case("wheelset_deadband"))
    rec = c.optimize(vary={"K_psi": (50000, 300000)}, constraints=["frequency_hz <= 3"])
    assert_same_record(rec, out, "iterations")
    assert "optimize" in c.sections
    # The 3 Hz limit is active at the optimum (a KKT point on the constraint).
    assert rec.results["frequency_hz"] == pytest.approx(3.0, rel=1e-8)


def test_geometry_equals_the_cli(tmp_path):
    out = tmp_path / "g"
    cli(["geometry", case("geometry_s1002_uic60"), "--set", "track.yaw_per_mm=0.001", "--out", str(out)], tmp_path)
    g = dfcont.geometry(case("geometry_s1002_uic60"), set={"track.yaw_per_mm": 0.001})
    assert sorted(g) == ["conicity", "describing_functions", "geometry"]
    assert_same_record(g["geometry"], out, "geometry")
    # The yawed flange contact leads the axle (README: 11.4 mm at y = 6.3 mm).
    row = list(g["geometry"].columns["y"]).index(6.3)
    assert g["geometry"].columns["x_left"][row] == pytest.approx(11.39, abs=0.01)


def test_random_equals_the_cli(tmp_path):
    out = tmp_path / "r"
    cli(["random", case("random_duffing"), "--out", str(out)], tmp_path)
    assert_same_record(dfcont.Case(case("random_duffing")).random(), out, "psd")


def test_shoot_equals_the_cli_and_reports_progress(tmp_path):
    out = tmp_path / "s"
    cli(["shoot", case("rayleigh"), "--out", str(out)], tmp_path)
    events = []
    rec = dfcont.Case(case("rayleigh")).shoot(progress=events.append)
    assert_same_record(rec, out, "branch")
    assert events and events[-1]["label"].startswith("shoot")
    assert all(e["done"] <= e["total"] for e in events)
    # Floquet multipliers per row: complex, one fewer than the state size (the trivial one apart).
    assert rec.spectra[0].dtype == np.complex128 and rec.spectra[0].shape == (1,)


def test_simulate_equals_the_cli(tmp_path):
    out = tmp_path / "t"
    cli(["simulate", case("rayleigh"), "--t-end", "5", "--samples", "50", "--y0", "2,0", "--out", str(out)], tmp_path)
    h = dfcont.Case(case("rayleigh")).simulate(t_end=5, samples=50, y0=[2, 0])
    want = read_csv(out / "timehistory.csv")
    assert h["t"].shape == (51,) and h["q"].shape == (51, 1) and h["v"].shape == (51, 1)
    np.testing.assert_allclose(h["t"], want["t"], rtol=1e-12)
    np.testing.assert_allclose(h["q"][:, 0], want[h["dofs"][0]], rtol=1e-9)
    np.testing.assert_allclose(h["v"][:, 0], want[h["dofs"][0] + "_dot"], rtol=1e-9)


def test_validate_equals_the_cli(tmp_path):
    out = tmp_path / "v"
    cli(["validate", case("rayleigh"), "--points", "3", "--out", str(out)], tmp_path)
    got = dfcont.Case(case("rayleigh")).validate(points=3)
    want = json.load(open(out / "summary.json"))
    assert got["agreements"] == want["agreements"] and got["comparable"] == want["comparable"]
    for g, w in zip(got["points"], want["points"]):
        assert g["verdict"] == w["verdict"]
        assert g["df_amplitude"] == pytest.approx(w["df_amplitude"], rel=1e-12)
    assert isinstance(got["exact"], dfcont.Record) and len(got["exact"]) > 0


def test_a_case_from_a_string_equals_its_file():
    text = open(case("wheelset_deadband")).read()
    a = dfcont.Case.from_string(text, directory=os.path.join(SOURCE, "cases")).hunting()
    b = dfcont.Case(case("wheelset_deadband")).hunting()
    assert a.results == b.results
    np.testing.assert_array_equal(a.columns["amplitude"], b.columns["amplitude"])


def test_columns_have_the_documented_shapes_and_dtypes():
    rec = dfcont.Case(case("wheelset_deadband")).hunting()
    cols = rec.columns
    n = len(rec)
    assert cols["branch"].dtype == np.int64 and cols["point"].dtype == np.int64
    assert cols["label"].dtype.kind == "U"
    for name in rec.column_units:
        assert cols[name].dtype == np.float64 and cols[name].shape == (n,)
    assert rec.column_units["V"] == "ft/s" and rec.column_units["amp_y_w"] == "ft"
    assert "fold" in list(cols["label"])
    assert all(u.shape[0] == rec.unknowns[0].shape[0] for u in rec.unknowns)
    prov = rec.summary["provenance"]
    assert prov["version"] == dfcont.__version__ and prov["case"].endswith("wheelset_deadband.ini")


def test_errors_are_the_clis(tmp_path):
    missing = os.path.join(str(tmp_path), "nope.ini")
    p = cli(["hunting", missing], tmp_path, check=False)
    assert p.returncode == 2
    with pytest.raises(dfcont.Error) as e:
        dfcont.Case(missing)
    assert str(e.value) in p.stderr
    with pytest.raises(dfcont.Error, match="hunting.no_such_key"):
        dfcont.Case(case("wheelset_deadband"), set={"hunting.no_such_key": 1})
    with pytest.raises(dfcont.Error, match="y0 has 3 values"):
        dfcont.Case(case("rayleigh")).simulate(y0=[1, 2, 3])
    with pytest.raises(dfcont.Error, match=r"no \[forced\] section"):
        dfcont.Case(case("rayleigh")).forced()
    with pytest.raises(dfcont.Error, match="outside any"):
        dfcont.Case.from_string("V = 3\n")
    assert issubclass(dfcont.Error, ValueError)


def test_a_raising_progress_callback_stops_the_run():
    def stop(event):
        raise KeyboardInterrupt("enough")

    with pytest.raises(KeyboardInterrupt, match="enough"):
        dfcont.Case(case("rayleigh")).shoot(progress=stop)


def test_the_gil_is_released_during_a_computation():
    c = dfcont.Case(case("rayleigh"))
    t = threading.Thread(target=c.shoot)
    ticks = 0
    t.start()
    while t.is_alive():
        ticks += 1
    t.join()
    # Holding the GIL for the whole shooting run (seconds) would leave this loop a handful of turns.
    assert ticks > 10000


def test_the_example_script_prints_the_modules_critical_speed(tmp_path):
    script = os.path.join(SOURCE, "examples", "python", "plot_locus.py")
    p = subprocess.run([sys.executable, script, case("wheelset_deadband"), str(tmp_path / "locus.png")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    want = dfcont.Case(case("wheelset_deadband")).hunting().results["nonlinear_critical_speed"]
    assert "%.6g" % want in p.stdout


def test_hunting_restarts_from_a_saved_fold_as_the_cli_does(tmp_path):
    saved, again = tmp_path / "saved", tmp_path / "again"
    cli(["hunting", case("wheelset_deadband"), "--out", str(saved)], tmp_path)
    cli(["hunting", case("wheelset_deadband"), "--start", f"{saved}:fold", "--out", str(again)], tmp_path)
    rec = dfcont.Case(case("wheelset_deadband")).hunting(start=f"{saved}:fold")
    assert_same_record(rec, again, "branch")
    with pytest.raises(dfcont.Error, match="no row 100000"):
        dfcont.Case(case("wheelset_deadband")).hunting(start=f"{saved}:100000")


def test_write_gives_the_clis_files_and_never_clobbers_another_run(tmp_path):
    rec = dfcont.Case(case("wheelset_deadband")).hunting()
    mine = tmp_path / "mine"
    rec.write(str(mine))
    rec.write(str(mine))  # its own directory: replaced
    assert_same_record(rec, mine, "branch")
    assert json.load(open(mine / "summary.json"))["provenance"]["command_line"].startswith("python:")
    theirs = tmp_path / "theirs"
    cli(["hunting", case("wheelset_deadband"), "--out", str(theirs)], tmp_path)
    with pytest.raises(dfcont.Error, match="theirs"):
        rec.write(str(theirs))


def test_progress_callbacks_on_two_threads_stay_their_own():
    # Issue 42 item 2: one process-global sink; each thread got the other's events and a later
    # call with progress=True crashed on a sink already gone.
    seen = {0: [], 1: []}
    errors = []

    def work(k):
        try:
            dfcont.Case(case("rayleigh")).shoot(progress=lambda e: seen[k].append(threading.get_ident()))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    idents = []
    for t in threads:
        t.start()
    for t in threads:
        idents.append(t.ident)
        t.join()
    assert not errors
    for k in (0, 1):
        assert seen[k], "no events for thread %d" % k
        assert set(seen[k]) == {idents[k]}
    dfcont.Case(case("rayleigh")).shoot(progress=True)  # crashed before


def test_a_path_with_a_nul_is_refused():
    # Issue 42 item 9: the path was cut at the NUL and another file opened.
    with pytest.raises(dfcont.Error, match="NUL byte"):
        dfcont.Case(case("wheelset_deadband") + "\0junk")


def test_simulate_above_the_size_limit_needs_force_large():
    with pytest.raises(dfcont.Error, match="force_large=True"):
        dfcont.Case(case("wheelset_deadband")).simulate(samples=10000000)


def test_ctrl_c_stops_a_run_without_a_progress_callback():
    # Issue 42 (weak list): Ctrl-C waited for the whole computation unless a callback was given;
    # every progress step now looks for it.
    import signal
    import time

    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        dfcont.Case(case("duffing_softening")).validate(points=40)
    timer.join()
    assert time.monotonic() - t0 < 5.0


def test_wrong_argument_types_name_the_argument():
    # Issue 42 (weak list): "Unable to cast Python instance to C++ type".
    with pytest.raises(TypeError, match="y0 must be a list of numbers, not str"):
        dfcont.Case(case("rayleigh")).simulate(y0="1,0")
    with pytest.raises(TypeError, match="set must be a dict, a str or a list of str, not int"):
        dfcont.Case(case("rayleigh"), set=3)
