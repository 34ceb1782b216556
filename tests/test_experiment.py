"""Measurements, the differentiator and the calibration (issue 11), on data made by the model
or by a known motion, with noise: they must recover what made it."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import pneulaunch
from pneulaunch.cli import app
from pneulaunch.errors import ConfigError
from pneulaunch.experiment import chronograph, from_displacement, from_pixels, read_time_series
from pneulaunch.experiment.calibrate import Series, calibrate, read_experiment
from pneulaunch.experiment.differentiate import differentiate
from pneulaunch.solvers.batch import simulate_batch

runner = CliRunner()
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper_experiment" / "experiment.toml"


def launch_record(noise=5e-4, seed=0):
    """A camera's view of a launch at 1500 frames/s: at rest until 50 ms, then x = 40 (t-0.05)^2."""
    t = np.arange(0.0, 0.32, 1 / 1500)
    x = np.where(t > 0.05, 40.0 * (t - 0.05) ** 2, 0.0)
    return t, x + np.random.default_rng(seed).normal(0.0, noise, t.size)


def test_the_differentiator_recovers_a_known_velocity():
    t, x = launch_record()
    d = differentiate(t, x)
    truth = np.where(t > 0.05, 80.0 * (t - 0.05), 0.0)
    moving = t > 0.07
    assert d.noise == pytest.approx(5e-4, rel=0.1)  # the noise it estimated
    error = d.velocity[moving] - truth[moving]
    assert np.sqrt(np.mean(error**2)) < 0.05  # m/s, against 21 m/s at the end
    # its stated uncertainty is of the size of its error (within a factor of 2)
    assert 0.5 < np.sqrt(np.mean(error**2)) / np.median(d.velocity_std[moving]) < 2.0
    assert d.velocity_std[-1] > 2 * np.median(d.velocity_std)  # weakest at the end of the record
    assert "Savitzky-Golay" in d.method


def test_exit_time_and_velocity_with_their_uncertainty():
    t, x = launch_record()
    m = from_displacement("shot", t, x, tube_length=0.8)
    s = m.summary
    t_exit, v_exit = 0.05 + np.sqrt(0.8 / 40), 80 * np.sqrt(0.8 / 40)  # 0.19142 s, 11.314 m/s
    assert m.exited and s["exit_time_s"] == pytest.approx(t_exit, abs=4 * s["exit_time_std_s"] + 1e-5)
    assert s["exit_velocity_m_s"] == pytest.approx(v_exit, abs=4 * s["exit_velocity_std_m_s"])
    assert 0.05 <= s["start_time_s"] < 0.06  # 5 noise levels after it leaves rest
    assert [e.name for e in m.events] == ["start", "exit"]
    aligned = from_displacement("shot", t, x, tube_length=0.8, trigger="start")
    assert aligned.summary["start_time_s"] == 0.0


def test_a_time_series_file_with_units_and_shots(tmp_path):
    t, x = launch_record()
    path = tmp_path / "shots.csv"
    rows = ["shot,time [ms],displacement [mm]"]
    rows += [f"{k},{ti * 1e3:.6f},{xi * 1e3:.6f}" for k in ("a", "b") for ti, xi in zip(t, x, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    shots = read_time_series(path, tube_length=0.8)
    assert [m.name for m in shots] == ["shots:a", "shots:b"]
    assert shots[0].summary["exit_velocity_m_s"] == pytest.approx(11.314, abs=0.1)
    saved = shots[0].save(tmp_path / "m")
    assert {"summary", "histories", "plot"} <= set(saved)
    back = pneulaunch.experiment.Measurement.load(tmp_path / "m")
    assert back.summary["exit_velocity_m_s"] == shots[0].summary["exit_velocity_m_s"]
    assert back.units["velocity"] == "m/s"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "time [s],position [m]\n" + "\n".join(f"{i},{i}" for i in range(20)),
            "needs a 'displacement [unit]'",
        ),
        (
            "time [s],displacement\n" + "\n".join(f"{i},{i}" for i in range(20)),
            "column 'displacement' has no unit",
        ),
        (
            "time [s],displacement [furlong/s]\n" + "\n".join(f"{i},{i}" for i in range(20)),
            "displacement [furlong/s]",
        ),
        (
            "time [s],displacement [m]\n" + "\n".join(f"{20 - i},{i}" for i in range(20)),
            "time: must increase",
        ),
    ],
)
def test_bad_files_are_one_line_errors(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message.replace("[", r"\[").replace("]", r"\]")) as info:
        read_time_series(path, tube_length=0.8)
    assert "\n" not in str(info.value)


def test_pixels_with_two_marks_and_a_chronograph():
    t, x = launch_record(noise=0.0)
    frames = np.round(t * 1500)
    pixels = 100.0 + x * 500.0  # 500 px/m: marks 250 px apart are 0.5 m apart
    m = from_pixels("video", frames, pixels, fps=1500, marks=(100.0, 350.0, 0.5), tube_length=0.8)
    assert m.summary["exit_velocity_m_s"] == pytest.approx(11.314, rel=2e-3)
    c = chronograph("darts", [30.1, 29.7, 30.4])
    assert c.summary["exit_velocity_m_s"] == pytest.approx(30.0667, rel=1e-4) and c.summary["shots"] == 3
    with pytest.raises(ConfigError, match="scale"):
        from_pixels("video", frames, pixels, fps=1500)


def series_from_the_model(truth, pressures, shots=5, noise=0.15, seed=0):
    rng = np.random.default_rng(seed)
    made = []
    for p in pressures:
        c = pneulaunch.load_config(overrides=[f"cylinder.pressure={p}", f"robot.thrust_efficiency={truth}"])
        v = simulate_batch(c).exit_velocity_m_s[0]
        made.append(Series(p, {"cylinder.pressure": p}, v + rng.normal(0.0, noise, shots)))
    return made


def test_calibration_recovers_a_known_parameter_and_predicts_the_others():
    series = series_from_the_model(0.8, ["1.6 MPa", "2 MPa", "2.4 MPa", "2.8 MPa", "3 MPa"])
    fit = calibrate(pneulaunch.load_config(), series, {"robot.thrust_efficiency": [0.3, 1.0]},
                    train=["1.6 MPa", "2 MPa", "2.4 MPa"])  # fmt: skip
    low, high = fit.interval_95["robot.thrust_efficiency"]
    assert low < 0.8 < high and high - low < 0.05
    held_out = [s for s in fit.series if not s["train"]]
    assert len(held_out) == 2 and all(abs(s["error"]) < 0.3 for s in held_out)  # m/s, shots scatter 0.15
    assert fit.warnings == []


TRUTH = 0.55  # the thrust efficiency that makes the data of the interval tests
KEY = "robot.thrust_efficiency"


def exact_velocities(pressures, **keys):
    """The model's exit velocity [m/s] at each pressure, with ``keys`` (config key -> value)."""
    keys = {KEY: TRUTH} | keys
    return {p: simulate_batch(pneulaunch.load_config(overrides=[f"cylinder.pressure={p}"]
                                                     + [f"{k}={v}" for k, v in keys.items()]))
            .exit_velocity_m_s[0] for p in pressures}  # fmt: skip


def test_the_intervals_cover_the_truth_at_their_rate():
    """Issue 25: one series of three shots, each 3 % off the model made with a known thrust
    efficiency, trains; a second pressure is held out. Over 160 draws, the key's interval covers
    the truth, the held-out series' one-shot interval a fresh shot of it, and its mean interval
    its measured mean, each within the binomial 99.9 % band of 95 % (142-159 of 160). The
    bootstrap over three shots covered 66 % (docs/experiment.md), a known-scatter interval would
    cover 81 % (t with 2 degrees of freedom inside 1.96): both below the band."""
    from scipy.stats import binom

    draws, relative = 160, 0.03
    exact = exact_velocities(["2 MPa", "2.6 MPa"])
    covered = np.zeros(3, dtype=int)
    for seed in range(draws):
        rng = np.random.default_rng(seed)
        series = [
            Series(p, {"cylinder.pressure": p}, v * (1 + rng.normal(0.0, relative, 3)))
            for p, v in exact.items()
        ]
        fresh = exact["2.6 MPa"] * (1 + rng.normal(0.0, relative))
        fit = calibrate(pneulaunch.load_config(), series, {KEY: [0.3, 1.0]}, train=["2 MPa"])
        low, high = fit.interval_95[KEY]
        held_out = fit.series[1]
        one_low, one_high = held_out["predicted_interval_95_m_s"]
        covered += [low <= TRUTH <= high, one_low <= fresh <= one_high, held_out["measured_within_95"]]
    least, most = binom.interval(0.999, draws, 0.95)
    assert all(least <= c <= most for c in covered), f"covered {covered} of {draws}, band {least:g}-{most:g}"


def test_one_series_interval_is_students_t_of_its_mean():
    """With one key and one series, the profile interval is exact: the model's velocity at its
    ends is the mean of the shots -+ t(2; 0.975) s / sqrt(3), t = 4.303 for three shots."""
    from scipy.stats import t

    shots = np.array([8.31, 8.62, 8.90])  # m/s
    fit = calibrate(pneulaunch.load_config(), [Series("a", {}, shots)], {KEY: [0.3, 1.0]})
    ends = [exact_velocities(["2 MPa"], **{KEY: e})["2 MPa"] for e in fit.interval_95[KEY]]
    half = t.ppf(0.975, 2) * shots.std(ddof=1) / np.sqrt(3)
    assert ends == pytest.approx([shots.mean() - half, shots.mean() + half], abs=2e-3 * half)
    assert fit.intervals["degrees_of_freedom"] == 2 and fit.intervals["scatter"] == "estimated from the shots"
    assert fit.intervals["shot_scatter_relative"] == pytest.approx(shots.std(ddof=1) / shots.mean(), rel=1e-6)
    assert fit.bootstrap_interval_95 == {} and fit.warnings == []


def test_the_three_shot_example_holds_its_truth_where_the_bootstrap_did_not():
    """The user's case (docs/experiment.md): three shots made at a thrust efficiency of 0.55."""
    path = EXAMPLE.parents[1] / "three_shots" / "experiment.toml"
    series = read_experiment(path, pneulaunch.load_config())
    fit = calibrate(pneulaunch.load_config(), series, {KEY: [0.3, 1.0]}, train=["2 MPa"], bootstrap=40)
    assert fit.interval_95[KEY] == pytest.approx([0.5332, 0.5595], abs=2e-4)
    assert fit.bootstrap_interval_95[KEY][1] < TRUTH  # [0.5409, 0.5497]
    held_out = fit.series[1]
    assert held_out["predicted_interval_95_m_s"] == pytest.approx([10.77, 11.51], abs=0.01)
    assert held_out["measured_within_95"] is True


def test_a_fitted_value_at_a_bound_is_flagged_with_the_way_to_widen():
    """Issue 25: shots 5 % faster than the model allows at no seal friction fit the friction on
    its bound of 0 N; a thrust efficiency whose truth is above the range fits on its upper bound."""
    frictionless = exact_velocities(["2 MPa"], **{KEY: 1.0, "robot.seal_friction": 0.0})["2 MPa"]
    fast = [Series("fast", {}, frictionless * np.array([1.04, 1.05, 1.06]))]
    fit = calibrate(pneulaunch.load_config(), fast, {"robot.seal_friction": ["0 N", "2000 N"]})
    friction = fit.to_dict()["parameters"]["robot.seal_friction"]
    assert friction["at_bound"] == "lower" and friction["bounds"] == [0.0, 2000.0] and friction["unit"] == "N"
    assert friction["interval_95"][0] == 0.0 < friction["interval_95"][1]
    assert any("lower bound" in w and "widen the range below 0 N" in w for w in fit.warnings)
    strong = [Series("2 MPa", {}, np.array([8.5, 8.6, 8.7]) * exact_velocities(["2 MPa"])["2 MPa"] / 8.6)]
    inside = calibrate(pneulaunch.load_config(), strong, {KEY: [0.3, 0.7]})
    assert inside.parameters[KEY]["at_bound"] is None  # 0.55 in [0.3, 0.7]
    above = calibrate(pneulaunch.load_config(), strong, {KEY: [0.3, 0.5]})
    assert above.parameters[KEY]["at_bound"] == "upper"
    assert any("widen the range above 0.5" in w for w in above.warnings)


def test_the_bootstrap_on_request_says_three_shots_cannot_support_it():
    shots = exact_velocities(["2 MPa"])["2 MPa"] * np.array([0.97, 1.0, 1.02])
    fit = calibrate(pneulaunch.load_config(), [Series("a", {}, shots)], {KEY: [0.3, 1.0]}, bootstrap=12)
    (low, high), (b_low, b_high) = fit.interval_95[KEY], fit.bootstrap_interval_95[KEY]
    assert low < b_low and b_high < high  # the bootstrap's percentiles run narrow
    assert any(w.startswith("bootstrap_interval_95: a bootstrap over 3 shot(s)") for w in fit.warnings)
    assert fit.to_dict()["bootstrap"] == 12


def test_a_key_the_data_cannot_see_is_reported():
    series = series_from_the_model(1.0, ["2 MPa"], shots=4)
    # a valve that closes seconds after the launch is over: the exit cannot tell when
    fit = calibrate(pneulaunch.load_config(), series, {"valve.closing_time": ["5 s", "10 s"]})
    assert any("not identifiable" in w for w in fit.warnings)


def test_the_paper_experiment_and_the_cli_contract(tmp_path):
    out = str(tmp_path / "cal")
    result = runner.invoke(app, ["calibrate", "--preset", "minirobot", "--data", str(EXAMPLE), "--json",
                                 "--fit", "robot.thrust_efficiency=[0.2, 1]", "--out", out])  # fmt: skip
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) >= {"fitted", "interval_95", "correlation", "series"}
    assert data["fitted"]["robot.thrust_efficiency"] == pytest.approx(0.472, abs=0.01)
    series = data["series"][0]
    assert set(series) >= {"name", "train", "shots", "measured_mean_m_s", "measured_std_m_s", "predicted_m_s",
                           "error", "exited"}  # fmt: skip
    assert series["measured_mean_m_s"] == 7.3 and series["train"] is True
    # issue 25: a prediction interval per series, the method and each key's place in its range
    low, high = series["predicted_interval_95_m_s"]
    assert low < series["predicted_m_s"] < high and series["predicted_exit_time_interval_95_s"] is not None
    assert data["intervals"]["degrees_of_freedom"] == 1  # velocity and time, one key
    assert data["parameters"]["robot.thrust_efficiency"]["at_bound"] is None
    assert (tmp_path / "cal" / "calibrated_config.toml").exists()
    both = runner.invoke(app, ["calibrate", "--preset", "minirobot", "--data", str(EXAMPLE), "--json",
                               "--fit", "robot.thrust_efficiency=[0.2, 1]",
                               "--fit", 'robot.seal_friction=["200 N", "2000 N"]'])  # fmt: skip
    assert both.exit_code == 0
    assert "not separately identifiable" in both.output
    assert "the shots' scatter cannot be estimated (2 figures measured, 2 keys fitted)" in both.output
    at_bound = runner.invoke(app, ["calibrate", "--preset", "minirobot", "--data", str(EXAMPLE),
                                   "--fit", "robot.thrust_efficiency=[0.6, 1]"])  # fmt: skip
    assert at_bound.exit_code == 0
    (line,) = [w for w in at_bound.output.splitlines() if "at the lower bound of its range" in w]
    assert line.startswith("warning: robot.thrust_efficiency = 0.6 ") and "widen the range below 0.6" in line


def test_an_experiment_naming_an_unknown_key_is_a_one_line_error(tmp_path):
    path = tmp_path / "exp.toml"
    path.write_text(
        '[[series]]\nname = "a"\nset = { "cylinder.presure" = "2 MPa" }\nexit_velocity = [10.0]\n'
    )
    with pytest.raises(ConfigError, match=r"series 'a': set: cylinder.presure: unknown key \(did you mean"):
        read_experiment(path, pneulaunch.load_config())
    result = runner.invoke(
        app, ["calibrate", "--data", str(path), "--fit", "robot.thrust_efficiency=[0.2, 1]"]
    )
    assert result.exit_code == 2 and len(result.output.strip().splitlines()) == 1


def test_compare_takes_a_measurement_beside_a_simulation(tmp_path):
    t, x = launch_record()
    path = tmp_path / "shot.csv"
    path.write_text(
        "time [s],displacement [m]\n" + "\n".join(f"{a:.6f},{b:.7f}" for a, b in zip(t, x, strict=True))
    )
    assert runner.invoke(app, ["simulate", "--out", str(tmp_path / "model")]).exit_code == 0
    result = runner.invoke(
        app, ["compare", str(tmp_path / "model"), str(path), "--json", "--out", str(tmp_path / "c")]
    )
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    measured = report["runs"][1]
    assert measured["solver"] == "measurement" and measured["exit_velocity_m_s"] == pytest.approx(
        11.31, abs=0.1
    )
    assert measured["uncertainty"]["exit_velocity_std_m_s"] > 0
    assert "velocity" in measured["history_difference"]
    assert (tmp_path / "c" / "compare.png").exists()


def test_an_excel_file_is_read_like_a_csv(tmp_path):
    import pandas as pd

    t, x = launch_record()
    path = tmp_path / "shot.xlsx"
    pd.DataFrame({"time [s]": t, "displacement [cm]": x * 100}).to_excel(path, index=False)
    (shot,) = read_time_series(path, tube_length=0.8)
    assert shot.summary["exit_velocity_m_s"] == pytest.approx(11.314, abs=0.1)


def test_calibration_with_a_history_and_a_series_that_did_not_exit(tmp_path):
    """A series given as a measured record (its exit time and velocity), and one whose
    projectile stayed in the tube (a cylinder at 0.6 MPa cannot beat the 1060 N seal)."""
    config = pneulaunch.load_config(overrides=["robot.thrust_efficiency=0.8"])
    made = pneulaunch.simulate(config)
    t = np.arange(0.0, made.summary["exit_time_s"] + 0.02, 1 / 1500)
    x = np.interp(t, made["time"], made["displacement"], right=np.nan)
    beyond = np.isnan(x)  # past the exit: on at the exit velocity
    x[beyond] = 0.8 + made.summary["exit_velocity_m_s"] * (t[beyond] - made.summary["exit_time_s"])
    x = x + np.random.default_rng(3).normal(0.0, 3e-4, t.size)
    (tmp_path / "shot.csv").write_text(
        "time [s],displacement [m]\n" + "\n".join(f"{a:.7f},{b:.7f}" for a, b in zip(t, x, strict=True))
    )
    (tmp_path / "exp.toml").write_text(
        '[[series]]\nname = "record"\nhistory = "shot.csv"\n\n'
        '[[series]]\nname = "too weak"\nset = { "cylinder.pressure" = "0.6 MPa" }\nexited = false\n'
    )
    series = read_experiment(tmp_path / "exp.toml", pneulaunch.load_config())
    assert series[0].history.exited and not series[1].exited
    fit = calibrate(pneulaunch.load_config(), series, {"robot.thrust_efficiency": [0.3, 1.0]})
    assert fit.fitted["robot.thrust_efficiency"] == pytest.approx(0.8, abs=0.02)
    weak = fit.series[1]
    assert weak["exited"] is False and weak["predicted_m_s"] is None and weak["error"] is None


def test_a_video_file_is_tracked_like_a_folder(tmp_path):
    cv2 = pytest.importorskip("cv2")
    from pneulaunch.experiment.tracking import read_frames, track

    path = tmp_path / "shot.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30, (200, 80), False)
    if not writer.isOpened():
        pytest.skip("this OpenCV build writes no AVI")
    for k in range(20):
        image = np.full((80, 200), 20, np.uint8)
        image[30:50, 10 + 3 * k : 40 + 3 * k] = 220
        writer.write(image)
    writer.release()
    frames = read_frames(path)
    assert len(frames) == 20
    found = track(frames, (5, 25, 40, 30))  # the body and a margin of background
    assert found.position[-1] - found.position[0] == pytest.approx(57.0, abs=0.5)
