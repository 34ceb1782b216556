"""What of a config the CFD case represents, and what it refuses: every key the lumped model
honours is either in the case or refused here in one line naming it (docs/cfd.md, "What the
case represents").

Represented: the geometry, the robot (mass, friction, seal), the gas's molar mass, c_p,
viscosity and conductivity (a perfect gas), the water's density, the depth's ambient pressure,
and everything upstream of the breech (the cylinder, its gas model and heat model, the valve
and its law), which reaches the case as the lumped valve's mass flow and cylinder temperature.
That inflow is valid while the valve is choked (it then depends on the cylinder alone); a design
whose valve unchokes is refused unless ``allow_unchoked``, and then marked. The resistance of
the water (``robot.resistance_model``, the drag coefficients) and the gap's leak
(``leakage.gap_flow_coefficient``, and in air the gas blowing by through an open gap) are
what the CFD resolves itself, not inputs. In air (``environment.medium = "air"``) the medium's
phase is air as a perfect gas at the ambient pressure: the gas ahead of the projectile is
resolved, the reference for the lumped ``environment.ahead_model``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result


def refusal(config: LaunchConfig) -> str | None:
    """The first key of ``config`` the CFD case cannot represent, as a one-line message naming
    it and what to set; None when the case represents the whole config."""
    if config.cylinder.gas_model != "ideal":
        return (
            'cylinder.gas_model: the CFD\'s gas is a perfect gas; "real" is not represented '
            '(set cylinder.gas_model = "ideal" for the CFD case, or compare with the lumped model only)'
        )
    heat = config.heat_transfer
    if heat.model_of("tube") != "adiabatic":
        key = "heat_transfer.tube_model" if heat.tube_model is not None else "heat_transfer.model"
        return (
            f'{key}: the CFD\'s tube walls are adiabatic; "{heat.model_of("tube")}" is not represented '
            '(set heat_transfer.tube_model = "adiabatic"; the cylinder\'s heat model is, through the inflow)'
        )
    if config.tube.elevation != 0.0:
        return (
            "tube.elevation: the CFD case is a horizontal tube (no gravity); an inclined launch is not "
            "represented (set tube.elevation = 0 deg)"
        )
    if config.robot.thrust_efficiency != 1.0:
        return (
            "robot.thrust_efficiency: the CFD's gas pushes on the robot's own tail; a share of it is not "
            "represented (set robot.thrust_efficiency = 1)"
        )
    return None


def choked_until(result: Result) -> float | None:
    """When the lumped valve of ``result`` first unchokes while open [s]; None if it stays
    choked (or closed) throughout."""
    import numpy as np

    time = result["time"]
    choked = result["valve_choked"].astype(bool) | (result["valve_area"] <= 0)
    return None if choked.all() else float(time[np.argmin(choked)])


def unchoked_refusal(choked_until: float | None) -> str | None:
    """A one-line refusal of a design whose lumped valve unchokes before the end (``choked_until``
    [s], None: choked throughout): after it the inflow table would carry the lumped tube's back
    pressure, not the CFD's."""
    if choked_until is None:
        return None
    return (
        f"valve: unchokes at {choked_until:.4g} s (the lumped tube passes the critical pressure ratio); "
        "the CFD's inflow is the lumped valve's, valid only while choked: raise cylinder.pressure or "
        "lower valve.area, or pass --allow-unchoked to run it marked"
    )
