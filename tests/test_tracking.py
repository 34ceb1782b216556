"""The video tracker on a sequence it renders itself, with a known motion, noise, bubbles and a
partial occlusion (issue 11)."""

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from pneulaunch.cli import app

cv2 = pytest.importorskip("cv2")
runner = CliRunner()
SCALE = 500.0  # px/m


def render(folder, n=120, seed=0):
    """A 60 x 30 px body with a darker window, drawn with 1/8 px resolution (so its edges move
    by fractions of a pixel), on a noisy background (sigma 8 of 255), with bright bubbles in
    every third frame and a dark bar over a third of the body in frames 60-65. It moves by
    0.01 k^2 px in frame k (a constant acceleration)."""
    rng = np.random.default_rng(seed)
    height, width, fine = 120, 420, 8
    truth = 20.0 + 0.01 * np.arange(n) ** 2
    for k in range(n):
        canvas = np.full((height, width * fine), 30.0, np.float32)
        left = round(truth[k] * fine)
        canvas[45:75, left : left + 60 * fine] = 200.0
        canvas[55:65, left + 10 * fine : left + 20 * fine] = 90.0
        image = canvas.reshape(height, width, fine).mean(axis=2)
        if k % 3 == 0:
            for _ in range(4):
                centre = (int(rng.uniform(0, width)), int(rng.uniform(30, 90)))
                cv2.circle(image, centre, int(rng.uniform(3, 8)), 230.0, -1)
        if 60 <= k < 66:
            image[:, int(truth[k]) + 5 : int(truth[k]) + 25] = 25.0
        image = np.clip(image + rng.normal(0.0, 8.0, image.shape), 0, 255).astype(np.uint8)
        cv2.imwrite(str(folder / f"frame{k:04d}.png"), image)
    return truth


def test_the_tracker_recovers_a_synthetic_motion_to_a_tenth_of_a_pixel(tmp_path):
    frames = tmp_path / "frames"
    frames.mkdir()
    truth = render(frames)
    out = tmp_path / "track.csv"
    result = runner.invoke(app, ["track", str(frames), "--fps", "1500", "--scale", "500 px/m",
                                 "--roi", "20,45,60,30", "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out)
    assert list(table.columns[:2]) == ["time [s]", "displacement [m]"]
    error_px = table["displacement [m]"].to_numpy() * SCALE - (truth - truth[0])
    assert np.sqrt(np.mean(error_px**2)) < 0.15  # measured: 0.094 px RMS, 0.20 px at most
    assert np.abs(error_px).max() < 0.4
    assert table["trusted [-]"].sum() < len(table)  # the occluded frames are marked, not trusted
    # velocity: 0.02 k px per frame, 0.06 k m/s; a 0.1 px position noise over 80 ms leaves
    # about 0.1 m/s of it (3 % of the mean), as the differentiator states
    k = np.arange(len(table))
    velocity = table["velocity [m/s]"].to_numpy()
    assert np.median(np.abs(velocity[10:-10] - 0.06 * k[10:-10])) < 0.2


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--roi", "20,45,60"], "--roi: give X,Y,W,H"),
        (["--roi", "400,45,60,30"], "is not a region"),
        (["--scale", "fast"], "--scale: write pixels per length"),
        (["--axis", "z"], "--axis: must be 'x' or 'y'"),
    ],
)
def test_bad_tracking_input_is_a_one_line_error(tmp_path, args, message):
    frames = tmp_path / "frames"
    frames.mkdir()
    render(frames, n=3)
    base = {"--fps": "1500", "--scale": "500 px/m", "--roi": "20,45,60,30", "--axis": "x"}
    for key, value in zip(args[::2], args[1::2], strict=True):
        base[key] = value
    result = runner.invoke(app, ["track", str(frames), *[a for kv in base.items() for a in kv]])
    assert result.exit_code == 2 and message in result.output
