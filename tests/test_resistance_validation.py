"""Issue 13 item 5: the refined resistance against the coupled CFD of five designs.

The data (docs/data/cfd-resistance/, written by scripts/resistance_validation.py) hold each
design's config and the CFD's exit figures; the lumped model is run here again, so a change
to the model that loses the agreement fails.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pneulaunch

DATA = Path(__file__).resolve().parents[1] / "docs" / "data" / "cfd-resistance"
SUMMARY = json.loads((DATA / "summary.json").read_text())
# issue 24: the same five designs re-run on the corrected CFD (the wedge's share, the records,
# the inflow's step cap), all on the coarse grid
RERUN = DATA.parent / "cfd-resistance-issue24"
RERUN_SUMMARY = json.loads((RERUN / "summary.json").read_text())
RUNS = [(DATA, SUMMARY, name) for name in sorted(SUMMARY)] + [
    (RERUN, RERUN_SUMMARY, name) for name in sorted(RERUN_SUMMARY)
]


@pytest.mark.parametrize(("data", "summary", "name"), RUNS, ids=[f"{d.name}-{n}" for d, _, n in RUNS])
def test_refined_resistance_is_within_2_percent_of_the_cfd(data, summary, name):
    row = summary[name]
    config = pneulaunch.load_config(data / f"{name}.toml", overrides=["robot.resistance_model=refined"])
    result = pneulaunch.simulate(config)
    cfd = row["cfd"]["exit_velocity_m_s"]
    assert result.summary["exit_velocity_m_s"] == pytest.approx(cfd, rel=0.02)
    assert result.summary["exit_velocity_m_s"] == pytest.approx(
        row["lumped"]["refined"]["exit_velocity_m_s"], rel=1e-6
    )  # the committed figures are the model's


def test_the_blind_checks_were_not_calibrated_on():
    roles = {name: row["role"] for name, row in SUMMARY.items()}
    assert sorted(roles.values()).count("blind") == 2
    paper = [abs(row["lumped"]["paper"]["exit_velocity_error"]) for row in SUMMARY.values()]
    refined = [abs(row["lumped"]["refined"]["exit_velocity_error"]) for row in SUMMARY.values()]
    assert max(refined) < 0.02 < max(paper)
