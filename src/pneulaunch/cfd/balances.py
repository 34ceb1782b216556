"""The gas region's balances in a CFD run (``cfd post``'s ``verification``): its mass and its
first law, each against an independent reference, and the held chamber against the lumped
model.

- **Mass**: the gas in the domain (``gasMass``, the integral of alpha.air x its density) against
  the lumped model's initial tube gas, p V / (R T), plus the breech inflow the case prescribes
  (the lumped valve flow's table). The initial gas is not the CFD's own first record: that would
  hide an error of the mesh's volume or of the wedge share.
- **Energy** (first law of the gas region): the gas's internal energy U = integral of alpha.air p
  dV / (gamma - 1) (a perfect gas: rho e = rho c_v T = p / (gamma - 1), e from 0 K), against its
  initial value plus the enthalpy let in, integral of m_dot c_p T_cylinder dt (the breech
  inflow's mass flow and temperature tables), less the work the gas does on the robot and the
  water, integral of p_mean dV_gas with p_mean = integral of alpha.air p dV / V_gas. Left out,
  and so measured by the balance: the gas's kinetic energy (of order v^2 / (2 c_p T) = 2e-4 at
  10 m/s), the heat the interface cells exchange with the water (a VOF cell has one
  temperature), and the time discretisation.
- **Held chamber**: the chamber probe's pressure against the lumped tube pressure from t = 0 to
  the robot's release, where both describe the same closed chamber filled by the same inflow.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pneulaunch.cfd.records import records

if TYPE_CHECKING:
    from pneulaunch.cfd.post import CFDLaunch
    from pneulaunch.config import LaunchConfig
    from pneulaunch.result import Result

GAS_RECORD = "gasMass/*/volFieldValue.dat"  # time, integral of alpha.air rho.air, of alpha.air p
VOLUME_RECORD = "gasVolume/*/volFieldValue.dat"  # time, integral of alpha.air
INITIAL_LOG = "log.pneulaunch-initial-gas"


def _integral(flow: np.ndarray, time: np.ndarray) -> np.ndarray:
    """The running trapezoid integral of ``flow`` over ``time`` (0 at the first time)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (flow[1:] + flow[:-1]) * np.diff(time))])


def _let_in(t: np.ndarray, time: np.ndarray, flow: np.ndarray) -> np.ndarray:
    """What the breech let in by the times ``t``: the integral of the inflow table ``flow`` at
    ``time``, which the case holds at its last value after the lumped run's end (a CFD robot
    slower than the lumped one is still fed, :func:`pneulaunch.cfd.fields._table`)."""
    total = np.interp(t, time, _integral(flow, time))
    return total + np.clip(t - time[-1], 0.0, None) * flow[-1]


def _up_to_exit(launch: CFDLaunch, t: np.ndarray) -> np.ndarray:
    """Which record times are at or before the exit (all of them in a run that did not exit)."""
    exit_ = launch.exit()
    return t <= (exit_[0] if exit_ else math.inf)


def initial_gas_mass(case: Path) -> float | None:
    """The CFD's gas at t = 0 [kg, whole launcher]: the ``gasMass`` function object evaluated
    on the written fields of time 0 (``compressibleInterDyMFoam -postProcess -time 0``, in a copy
    of the case's ``0``, ``constant`` and ``system`` so that no record of the run is touched);
    cached in ``log.pneulaunch-initial-gas``. None without OpenFOAM or a meshed case."""
    from pneulaunch.cfd.dictionaries import SOLVER
    from pneulaunch.cfd.metadata import CaseMetadata
    from pneulaunch.cfd.run import environment, openfoam_available

    log = case / INITIAL_LOG
    if not log.exists():
        if not openfoam_available() or not (case / "constant" / "polyMesh").is_dir():
            return None
        with tempfile.TemporaryDirectory() as scratch:
            copy = Path(scratch) / "case"
            for part in ("0", "constant", "system"):
                shutil.copytree(case / part, copy / part, symlinks=True)
            done = subprocess.run(
                [SOLVER, "-postProcess", "-time", "0"],
                cwd=copy,
                capture_output=True,
                text=True,
                env=environment(),
            )
        if done.returncode != 0:
            return None
        log.write_text(done.stdout)
    found = re.search(r"of thermo:rho\.air = (\S+)", log.read_text())
    if found is None:
        return None
    return float(found.group(1)) / CaseMetadata.read(case).wedge_share


def gas_mass_balance(case: Path, launch: CFDLaunch, lumped: Result) -> dict[str, float] | None:
    """The gas in the domain against the lumped model's initial tube gas plus the breech
    inflow, up to the exit: ``gas_mass_balance_error`` the largest relative difference, and at
    the exit; ``initial_gas_mass_error`` the CFD's gas at t = 0 against p V / (R T) of the
    lumped tube (where OpenFOAM can evaluate it)."""
    t, values = records(case, GAS_RECORD)
    if len(t) < 2:
        return None
    share = launch.info.wedge_share
    keep = _up_to_exit(launch, t)
    t, mass = t[keep], values[keep, 0] / share
    initial = float(lumped["tube_gas_mass"][0])
    gained = _let_in(t, lumped["time"], lumped["valve_mass_flow"])
    error = (mass - initial - gained) / (initial + gained)
    result = {
        "gas_mass_balance_error": float(np.max(np.abs(error))),
        "gas_mass_balance_error_at_end": float(error[-1]),
        "gas_mass_at_end_kg": float(mass[-1]),
    }
    cfd_initial = initial_gas_mass(case)
    if cfd_initial is not None:
        result["initial_gas_mass_error"] = cfd_initial / initial - 1.0
    return result


def gas_energy_balance(
    case: Path, launch: CFDLaunch, config: LaunchConfig, lumped: Result
) -> dict[str, float] | None:
    """The gas region's first law up to the exit (module docstring): ``gas_energy_balance_error``
    the largest of |U - U_0 - H_in + W| over the run relative to the largest of |H_in|, |W| and
    |U - U_0| over it, and the terms at the end [J, whole launcher]. None for a case made
    before the records it needs."""
    from pneulaunch.physics.gas import get_gas

    t, values = records(case, GAS_RECORD, columns=2)
    tv, volume = records(case, VOLUME_RECORD)
    if len(t) < 2 or len(tv) < 2 or values.shape[1] < 2 or np.isnan(values[:, 1]).all():
        return None
    share = launch.info.wedge_share
    keep = _up_to_exit(launch, t)
    t, pressure_volume = t[keep], values[keep, 1] / share  # integral of alpha.air p dV [J]
    gas_volume = np.interp(t, tv, volume[:, 0] / share)
    species = get_gas(config.cylinder.gas)
    gamma = species.kappa
    internal = pressure_volume / (gamma - 1.0)
    lt = lumped["time"]
    enthalpy_in = _let_in(t, lt, lumped["valve_mass_flow"] * species.cp * lumped["cylinder_temperature"])
    mean_pressure = pressure_volume / gas_volume
    # the work from the start: the gas at t = 0 fills the chamber at the lumped initial state
    initial_volume = float(lumped["tube_gas_volume"][0])
    initial_internal = float(lumped["tube_pressure"][0]) * initial_volume / (gamma - 1.0)
    p_all = np.concatenate([[float(lumped["tube_pressure"][0])], mean_pressure])
    v_all = np.concatenate([[initial_volume], gas_volume])
    work = np.cumsum(0.5 * (p_all[1:] + p_all[:-1]) * np.diff(v_all))
    change = internal - initial_internal
    # relative to the largest energy exchanged over the run (as the lumped model's budgets)
    scale = max(float(np.max(np.abs(terms))) for terms in (enthalpy_in, work, change)) or 1.0
    error = (change - enthalpy_in + work) / scale
    return {
        "gas_energy_balance_error": float(np.max(np.abs(error))),
        "gas_energy_balance_error_at_end": float(error[-1]),
        "gas_internal_energy_change_j": float(change[-1]),
        "gas_enthalpy_in_j": float(enthalpy_in[-1]),
        "gas_work_j": float(work[-1]),
    }


def held_chamber(launch: CFDLaunch, lumped: Result) -> dict[str, float] | None:
    """The chamber probe against the lumped tube pressure while the robot is held (t = 0 to its
    release): ``held_chamber_pressure_deviation``, the largest relative difference."""
    start = launch.start_time()
    t, p = launch.chamber_time, launch.chamber_pressure
    if len(t) == 0:
        return None
    held = t <= (start if start is not None else t[-1])  # never released: held throughout
    if not held.any():
        return None
    reference = np.interp(t[held], lumped["time"], lumped["tube_pressure"])
    deviation = p[held] / reference - 1.0
    k = int(np.argmax(np.abs(deviation)))
    return {"held_chamber_pressure_deviation": float(deviation[k]), "held_until_s": float(t[held][-1])}
