"""The verification checks of `cfd post` on synthetic function-object output (no OpenFOAM)."""

import math

import numpy as np
import pytest

from pneulaunch.cfd import records, verify


def test_gci_recovers_the_order_and_the_limit_of_a_known_sequence():
    """f(h) = 1 + 0.3 h^1.5 on grids h = 1, 1.4, 2 (unequal ratios, like 2.5/3.5/5 mm)."""
    h = np.array([1.0, 1.4, 2.0])
    f = 1.0 + 0.3 * h**1.5
    g = verify.grid_convergence_index(f[0], f[1], f[2], h[1] / h[0], h[2] / h[1])
    assert g["apparent_order"] == pytest.approx(1.5, rel=1e-9)
    assert g["extrapolated"] == pytest.approx(1.0, rel=1e-12)
    # GCI = 1.25 |e21| / (r^p - 1): 1.25 times the fine grid's true error, here 0.3 / 1.3
    assert g["gci_fine"] == pytest.approx(1.25 * 0.3 / 1.3, rel=1e-9)
    assert not g["oscillatory"]


def test_gci_of_the_old_three_grids_is_the_issue_figure():
    """12.026 / 12.047 / 12.065 m/s: with one ratio of 1.4 the order is 0.46 and the GCI 1.1 %
    (the issue's figures); with the grids' own ratios (2.5 / 3.5 / 5 mm: 1.4 and 1.43) the
    q(p) term of the unequal ratios matters at so low an order: 0.28 and 1.9 %."""
    equal = verify.grid_convergence_index(12.065, 12.047, 12.026, 1.4, 1.4)
    assert equal["apparent_order"] == pytest.approx(math.log(21 / 18) / math.log(1.4), rel=1e-9)
    assert equal["apparent_order"] == pytest.approx(0.458, abs=1e-3)
    assert equal["gci_fine"] == pytest.approx(0.0112, abs=2e-4)
    own = verify.grid_convergence_index(12.065, 12.047, 12.026, 3.5 / 2.5, 5.0 / 3.5)
    assert own["apparent_order"] == pytest.approx(0.276, abs=1e-3)
    assert own["gci_fine"] == pytest.approx(0.0191, abs=2e-4)


def test_gci_takes_roaches_factor_of_three_outside_the_asymptotic_range():
    """Formal order 2, observed 1.5: not the asymptotic range, so Fs = 3 with the order bounded
    to the formal one; observed 1.95 (within 10 %): Fs = 1.25 as before."""
    h = np.array([1.0, 1.4, 2.0])
    f = 1.0 + 0.3 * h**1.5
    far = verify.grid_convergence_index(f[0], f[1], f[2], 1.4, 2.0 / 1.4, formal_order=2.0)
    assert far["safety_factor"] == 3.0 and far["apparent_order"] == pytest.approx(1.5, rel=1e-9)
    assert far["gci_fine"] == pytest.approx(3.0 * abs(f[1] - f[0]) / f[0] / (1.4**1.5 - 1), rel=1e-9)
    g = 1.0 + 0.3 * h**1.95
    near = verify.grid_convergence_index(g[0], g[1], g[2], 1.4, 2.0 / 1.4, formal_order=2.0)
    assert near["safety_factor"] == 1.25
    assert verify.numerical_uncertainty(0.003, 0.004) == pytest.approx(0.005)


def _write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def test_records_join_restarts_and_a_restart_supersedes_what_followed_its_start(tmp_path):
    """A run that restarted at 0.2 abandoned the first pass's 0.3: it is not read."""
    _write(tmp_path / "postProcessing/probe/0/p", "# Time p\n0.1 1.0\n0.2 2.0\n0.3 3.0\n")
    _write(tmp_path / "postProcessing/probe/0.2/p", "# restart\n0.2 20.0\n0.4 40.0\n")
    t, values = records.records(tmp_path, "probe/*/p")
    assert t.tolist() == [0.1, 0.2, 0.4]
    assert values[:, 0].tolist() == [1.0, 20.0, 40.0]
    _write(tmp_path / "postProcessing/u/0/U", "0.1 (1 2 3) (4 5 6)\n")
    _, vectors = records.records(tmp_path, "u/*/U", columns=4)
    assert vectors[0].tolist() == [1, 2, 3, 4]


def test_a_second_pass_from_the_same_start_folder_supersedes_the_first(tmp_path):
    """OpenFOAM writes FILE_<start> beside FILE when a run starts again from a folder's time
    (the held stage going back to 0): the first pass's records past the second's start are an
    abandoned run, and the moving run that follows starts a folder of its own."""
    first = "# Time m\n1e-05 1.0\n2e-05 2.0\n3e-05 3.0\n5e-05 5.0\n"
    _write(tmp_path / "postProcessing/gasMass/0/volFieldValue.dat", first)
    _write(tmp_path / "postProcessing/gasMass/0/volFieldValue_0.dat", "# Time m\n1.1e-05 1.1\n2.5e-05 2.5\n")
    _write(tmp_path / "postProcessing/gasMass/2.5e-05/volFieldValue.dat", "# Time m\n4e-05 4.0\n")
    _write(tmp_path / "postProcessing/gasMass/0/volFieldValue_old.txt", "9 9\n")  # not a pass
    passes = records.passes(tmp_path, "gasMass/*/volFieldValue.dat")
    assert [(start, path.name) for start, path in passes] == [
        (0.0, "volFieldValue.dat"),
        (0.0, "volFieldValue_0.dat"),
        (2.5e-05, "volFieldValue.dat"),
    ]
    t, values = records.records(tmp_path, "gasMass/*/volFieldValue.dat")
    assert t.tolist() == [1.1e-05, 2.5e-05, 4e-05]  # nothing of the first pass, none twice
    assert values[:, 0].tolist() == [1.1, 2.5, 4.0]


def test_force_bins_take_the_axial_total_of_each_bin(tmp_path):
    header = (
        "# Force bins\n# bins : 3\n# x co-ords : 0 0 0\n# y co-ords : 0.01 0.03 0.05\n"
        "# z co-ords : 0 0 0\n#\n"
        "# Time 0:(total) 0:(pressure) 0:(viscous) ...\n"
    )
    row = "0.5 " + " ".join(f"({b} 0 0) ({b} 0 0) (0 0 0)" for b in (1.5, -2.0, 3.25)) + "\n"
    _write(tmp_path / "postProcessing/sealForce/0/forceBin.dat", header + row)
    t, centres, bins = records.force_bins(tmp_path)
    assert t.tolist() == [0.5] and centres.tolist() == [0.01, 0.03, 0.05]
    assert bins[0].tolist() == [1.5, -2.0, 3.25]


def test_mesh_stretch_of_the_layered_motion():
    class Launch:
        displacement = np.array([0.0, 0.9])

    s = verify.mesh_stretch(Launch(), chamber_length=1.53, ahead_length=2.8)
    assert s["rear_cell_stretch"] == pytest.approx(2.43 / 1.53)
    assert s["front_cell_squeeze"] == pytest.approx(1.9 / 2.8)
    assert math.isclose(s["rear_cell_stretch"], 1.588, rel_tol=1e-3)


def test_the_cost_of_a_run_begun_at_breakaway_is_all_moving(tmp_path):
    """read_timing: a run that begins at its release (``--start breakaway``) has no held stage."""
    from types import SimpleNamespace

    from pneulaunch.cfd.post import read_timing

    steps = [SimpleNamespace(time=0.0593 + 1e-4 * k, cpu=0.5 * k, wall=1.0 * k) for k in range(1, 11)]
    for start, held, moving in ((0.0593, None, 5.0), (0.05955, 5.0, 5.0), (None, 5.0, None)):
        launch = SimpleNamespace(steps=steps, start_time=lambda s=start: s)
        timing = read_timing(tmp_path, launch)
        assert timing["cpu_time_s"] == 5.0
        assert timing["held_cpu_s_per_ms"] == (pytest.approx(held) if held else None)
        assert timing["moving_cpu_s_per_ms"] == (pytest.approx(moving) if moving else None)


def test_the_inflow_is_held_at_its_last_value_after_the_lumped_run():
    """A CFD robot slower than the lumped one is still fed at the table's last value (the case's
    tables are held after their last row): the balance counts that gas too."""
    from pneulaunch.cfd.balances import _let_in

    time = np.array([0.0, 1.0, 2.0])
    flow = np.array([0.0, 2.0, 2.0])
    assert _let_in(np.array([1.0, 2.0, 3.5]), time, flow).tolist() == [1.0, 3.0, 6.0]
