"""The video tracker on a sequence it renders itself, with a known motion, noise, bubbles and a
partial occlusion (issue 11)."""

import re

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
    assert np.sqrt(np.mean(error_px**2)) < 0.15  # measured: 0.091 px RMS, 0.19 px at most
    assert np.abs(error_px).max() < 0.4
    # the six frames with the dark bar are found by the body's visible parts, and say so
    assert set(table["found_by"][60:66]) == {"parts"} and table["trusted [-]"][60:66].all()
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
        (["--overlay", "lock.jpg"], "--overlay: must be a .png file"),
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


# --- issue 25: tracking that survives occlusion, bubbles and a changing background -----------
# A launch of 120 frames: the 60 x 30 px body of render() from rest at 20 px, accelerating at
# ACCEL px/frame^2, on 420 x 120 px frames with noise of sigma 8 and 14 bright bubbles drifting
# up through the picture. TIGHT is the body's region; LOOSE adds 8 px of background around it,
# as a region drawn by hand does.
ACCEL = 0.04
TIGHT, LOOSE = (20, 45, 60, 30), (12, 37, 76, 46)
FOUND = {"template", "parts", "reacquired"}


def _body(left, background):
    """The body with its left edge at ``left`` [px] (1/8 px resolution) on ``background``."""
    fine = 8
    canvas = np.repeat(background, fine, axis=1).astype(np.float32)
    start = round(left * fine)
    canvas[45:75, start : start + 60 * fine] = 200.0
    canvas[55:65, start + 10 * fine : start + 20 * fine] = 90.0
    return canvas.reshape(background.shape[0], background.shape[1], fine).mean(axis=2)


def _panel(k, x, y):
    """A lit panel 100 px wide drifting behind the path (as bright as the body, so that its
    outline fades there), a vertical gradient that turns over and a travelling ripple."""
    centre = 230 + 40 * np.sin(k / 30.0)
    panel = 170.0 / (1 + np.exp(-(x - centre + 50) / 6)) / (1 + np.exp((x - centre - 50) / 6))
    return 30 + panel + 0.4 * y * np.cos(k / 20.0) + 20 * np.sin(2 * np.pi * (x / 200.0 - k / 60.0))


def sequence(kind, accel=ACCEL, n=120, seed=0):
    """The frames (uint8) and the body's true left edge [px] of a launch seen through trouble:

    - ``bubble``: a bubble of radius 40 px, brighter than the body, that the body overtakes:
      it sweeps over the body from front to back at 2 px/frame (frames 30-110), hiding it
      wholly for about ten frames and partly for some sixty;
    - ``cloud``: a cloud of 40 bubbles, new every frame, over the body's front half in frames
      40-80 and over all of it in frames 55-65;
    - ``background``: the lit panel of :func:`_panel`, a global flicker of 15 % and two
      saturated frames (a flash) at 90 and 91.
    """
    rng = np.random.default_rng(seed)
    truth = 20.0 + 0.5 * accel * np.arange(n) ** 2
    drifting = [
        (rng.uniform(0, 420), rng.uniform(0, 120), rng.uniform(3, 9), rng.uniform(0.5, 2)) for _ in range(14)
    ]
    x, y = np.arange(420)[None, :], np.arange(120)[:, None]
    frames = []
    for k in range(n):
        flat = np.full((120, 420), 30.0)
        image = _body(
            truth[k], np.broadcast_to(_panel(k, x, y), (120, 420)) if kind == "background" else flat
        )
        if kind == "bubble" and 30 <= k < 110:
            cv2.circle(image, (int(truth[k] + 110 - 2.0 * (k - 30)), 60), 40, 235.0, -1)
        if kind == "cloud" and 40 <= k < 80:
            front, reach = truth[k] + 60, (60 if 55 <= k < 65 else 30)
            for _ in range(40):
                centre = (int(rng.uniform(front - reach, front + 8)), int(rng.uniform(42, 78)))
                cv2.circle(image, centre, int(rng.uniform(4, 9)), float(rng.uniform(200, 245)), -1)
        for bx, by, radius, speed in drifting:
            cv2.circle(image, (int(bx), int((by - speed * k) % 140 - 10)), int(radius), 235.0, -1)
        if kind == "background":
            image = np.full_like(image, 255.0) if k in (90, 91) else image * (1 + 0.15 * np.sin(k / 7))
        frames.append(np.clip(image + rng.normal(0.0, 8.0, image.shape), 0, 255).astype(np.uint8))
    return frames, truth


@pytest.mark.parametrize(
    ("kind", "roi", "accel"),
    [("bubble", TIGHT, ACCEL), ("cloud", LOOSE, ACCEL), ("background", LOOSE, 0.02)],
)
def test_the_body_is_followed_to_the_end_through_occlusion_and_a_changing_background(kind, roi, accel):
    """Measured (issue 25), RMS / largest error, before -> after: bubble 84 / 218 px (lost for
    good at frame 58) -> 0.12 / 0.41 px; cloud 3.1 / 14 px -> 0.12 / 0.38 px; background
    7.1 / 32 px -> 0.087 / 0.25 px."""
    from pneulaunch.experiment.tracking import track

    frames, truth = sequence(kind, accel)
    found = track(frames, roi)
    error = found.position - (truth + roi[0] - TIGHT[0])
    assert np.sqrt(np.mean(error**2)) < 0.3
    assert np.abs(error).max() < 1.0
    assert set(found.found_by) <= {"template", "parts", "reacquired", "interpolated", "predicted"}
    assert set(found.found_by[-10:]) <= FOUND  # followed to the end of the record
    assert found.trusted.mean() > 0.8
    assert np.array_equal(found.trusted, np.isin(found.found_by, list(FOUND)))


def test_a_hidden_body_is_reacquired_and_its_frames_say_how_they_were_found():
    from pneulaunch.experiment.tracking import track

    frames, truth = sequence("bubble")
    found = track(frames, TIGHT)
    hidden = slice(66, 75)  # the bubble's centre within 8 px of the body's: all of it is covered
    assert not found.trusted[hidden].any()
    assert set(found.found_by[hidden]) == {"interpolated"}
    assert "reacquired" in set(found.found_by[75:])
    assert (found.found_by[40:110] == "parts").sum() >= 20  # partly hidden: found by what is seen
    assert np.abs(found.position[hidden] - truth[hidden]).max() < 0.5  # the gap filled by the motion


def test_track_prints_the_final_speed_and_the_trusted_share_and_draws_the_box(tmp_path):
    """The command as a user runs it on the bubble sequence: the speed at the last trusted
    frames is the true 0.04 x 119 px/frame = 14.28 m/s at 1500 frames/s and 500 px/m."""
    import matplotlib.image

    frames, _ = sequence("bubble")
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, image in enumerate(frames):
        cv2.imwrite(str(folder / f"frame{k:04d}.png"), image)
    out = tmp_path / "run" / "track.csv"
    command = [
        "track",
        str(folder),
        "--fps",
        "1500",
        "--scale",
        "500 px/m",
        "--roi",
        "20,45,60,30",
        "--out",
        str(out),
    ]
    result = runner.invoke(app, command)
    assert result.exit_code == 0, result.output
    speed = re.search(
        r"speed at the last trusted frames \((\d+)-(\d+)\): ([0-9.]+) \+- ([0-9.e-]+) m/s", result.output
    )
    assert speed and int(speed.group(2)) == 119
    assert float(speed.group(3)) == pytest.approx(0.04 * 119 * 1500 / 500, abs=0.3)
    table = pd.read_csv(out)
    share = re.search(r"trusted: (\d+) of 120 frames \(([0-9.]+) %\); found by (.*)", result.output)
    assert share and int(share.group(1)) == table["trusted [-]"].sum()
    assert float(share.group(2)) == pytest.approx(100 * table["trusted [-]"].mean(), abs=0.05)
    assert "reacquired" in share.group(3) and "interpolated" in share.group(3)
    assert list(table.columns) == [
        "time [s]", "displacement [m]", "velocity [m/s]", "correlation [-]", "trusted [-]", "found_by"
    ]  # fmt: skip
    assert set(table["found_by"]) == {"template", "parts", "reacquired", "interpolated"}
    overlay = out.with_suffix(".png")
    assert f"wrote {overlay}" in result.output
    picture = matplotlib.image.imread(overlay)
    assert picture.shape[0] > 300 and picture.shape[1] > 600
    custom = tmp_path / "pictures" / "lock.png"
    again = runner.invoke(app, [*command, "--overlay", str(custom)])
    assert again.exit_code == 0 and custom.exists()


def test_the_motion_fills_gaps_and_gives_the_final_speed_of_a_parabola():
    from pneulaunch.experiment.motion import fill_gaps, final_speed, jumps

    k = np.arange(80, dtype=float)
    true = 5.0 + 0.3 * k + 0.02 * k**2
    trusted = np.ones(80, dtype=bool)
    trusted[30:55] = trusted[70:] = False
    positions = np.where(trusted, true, np.nan)
    filled, how = fill_gaps(k, positions, trusted)
    assert np.allclose(filled, true, atol=1e-6)
    assert set(how[30:55]) == {"interpolated"} and set(how[70:]) == {"predicted"} and set(how[:30]) == {""}
    speed, error, first, last = final_speed(k, positions, trusted)
    assert speed == pytest.approx(0.3 + 0.04 * 69, abs=1e-6) and error < 1e-6 and (first, last) == (58, 69)
    noisy = true + np.random.default_rng(1).normal(0.0, 0.1, 80)
    noisy[20] += 3.0  # a match pulled aside by a bubble
    assert np.flatnonzero(jumps(k, noisy, np.ones(80, dtype=bool))).tolist() == [20]
    start = np.where(k < 30, 10.0, 10.0 + 0.15 * (k - 30) ** 2)  # at rest, then a hard launch
    assert not jumps(k, start + np.random.default_rng(2).normal(0.0, 0.1, 80), np.ones(80, dtype=bool)).any()


def test_the_overlay_shows_where_the_lock_was_lost_and_found_again():
    from pneulaunch.experiment.overlay import shown_frames

    found_by = np.array(["template"] * 40 + ["interpolated"] * 10 + ["reacquired"] + ["parts"] * 49)
    chosen = shown_frames(found_by, 8)
    assert {0, 99, 40, 50} <= set(chosen) and len(chosen) <= 8


def test_a_body_that_stopped_while_hidden_is_found_again_in_the_whole_frame():
    """A 25-frame flash hides the body just as a net stops it: the prediction runs on from
    4.8 px/frame, 145 px past it by the end of the flash and beyond the widening window. After
    ten frames lost the whole frame is searched, and the motion starts afresh from there."""
    from pneulaunch.experiment.tracking import track

    rng = np.random.default_rng(3)
    k = np.arange(120, dtype=float)
    truth = np.where(k < 60, 20.0 + 0.04 * k**2, 164.0 + 0.2 * (k - 60))
    flat = np.full((120, 420), 30.0)
    frames = [
        np.clip(_body(x, flat) + rng.normal(0.0, 8.0, flat.shape), 0, 255).astype(np.uint8) for x in truth
    ]
    frames[60:85] = [np.full((120, 420), 255, np.uint8)] * 25
    found = track(frames, TIGHT)
    assert set(found.found_by[60:85]) == {"interpolated"} and "reacquired" in set(found.found_by[85:])
    assert found.trusted[-30:].all()
    assert np.abs(found.position - truth)[found.trusted].max() < 0.5
