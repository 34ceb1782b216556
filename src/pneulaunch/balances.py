"""The mass and energy budgets of a run, from its initial and final states (``docs/physics.md``,
"Mass and energy balances").

Each budget is a first law or a mass balance of one part of the system, written from the
running integrals of the state (:data:`pneulaunch.model.STATE_NAMES`), so that a model error
or a missing term shows as a residual; the residuals are relative to the enthalpy carried
through the valve H (the energy the launch moves).
"""

from __future__ import annotations

import numpy as np

from pneulaunch import model, thermo
from pneulaunch.model import (
    E_AHEAD_OUT,
    E_DRAG,
    E_FRICTION,
    H_IN,
    H_LEAK,
    KE_OUT,
    M_AHEAD_OUT,
    M_B,
    M_E,
    M_LEAK,
    N_BASE,
    Q_CYL,
    Q_TUBE,
    T_B,
    U_E,
    W_BACK,
    W_GAP,
    W_ROBOT,
    W_WEIGHT,
    LaunchParameters,
)
from pneulaunch.physics import ahead


def budgets(y0: np.ndarray, y: np.ndarray, p: LaunchParameters) -> dict[str, float]:
    """Mass and energy budgets of a run between its initial state y0 and a later state y.

    Mass: m_B + m_E + the gas blown by is conserved (``initial_total_gas_mass_kg``: cylinder
    and dead volume); error relative to the total.
    Energy, checked separately and relative to the largest energy exchanged (H, the change of
    either gas's internal energy, the work on the robot):

    - cylinder: U_B0 - U_B = H - Q_B (eqs. 1-3 with the heat into the cylinder gas);
    - tube gas: U_E - U_E0 = H - W_robot - W_gap - H_blowby + Q_E (eq. 11);
    - robot and water: W_robot = KE + KE_out + drag + friction + back-pressure work + work
      against the weight + the thrust a non-flat tail does not deliver (eq. 18 x v);
    - the air ahead (gas-dynamic): E_ahead - E_ahead0 = back-pressure work + H_blowby - the
      energy through the muzzle, and its mass likewise (a budget of its own).

    ``energy_balance_error`` is the largest. Values in kg and J.
    """
    leaked = y[M_LEAK]
    mass0 = y0[M_B] + y0[M_E]
    mass = y[M_B] + y[M_E]
    u_b0 = thermo.cylinder_internal_energy(y0[M_B], y0[T_B], p)
    u_b = thermo.cylinder_internal_energy(y[M_B], y[T_B], p)
    enthalpy = y[H_IN]
    kinetic = model.kinetic_energy(y, p)
    # the size of the energies exchanged: H alone is no scale where what flows is a liquid, whose
    # enthalpy on the table's energy origin (the ideal gas's c_v T at 293.15 K) is near zero or
    # negative (cylinder.draw = "liquid": H = -1.8 kJ for 3.4 kJ of work on the robot)
    scale = max(abs(enthalpy), abs(u_b0 - u_b), abs(y[U_E] - y0[U_E]), abs(y[W_ROBOT]), 1e-300)
    cylinder_residual = (u_b0 - u_b) - (enthalpy - y[Q_CYL])
    tube_residual = (y[U_E] - y0[U_E]) - (enthalpy - y[W_ROBOT] - y[W_GAP] - y[H_LEAK] + y[Q_TUBE])
    # the share of the net pressure work a non-flat tail does not turn into thrust: eta is
    # constant, so it is (1 - eta) of the net work, no state of its own
    thrust_loss = (1.0 - p.thrust_efficiency) * (y[W_ROBOT] - y[W_BACK])
    mechanical_residual = y[W_ROBOT] - (
        kinetic + y[KE_OUT] + y[E_DRAG] + y[E_FRICTION] + y[W_BACK] + thrust_loss + y[W_WEIGHT]
    )
    residuals = [cylinder_residual, tube_residual, mechanical_residual]
    out = {
        "initial_total_gas_mass_kg": float(mass0),
        "final_total_gas_mass_kg": float(mass),
        "mass_balance_error": float(abs(mass + leaked - mass0) / mass0),
        "enthalpy_through_valve_j": float(enthalpy),
        "cylinder_internal_energy_change_j": float(u_b - u_b0),
        "tube_internal_energy_change_j": float(y[U_E] - y0[U_E]),
        "work_on_robot_j": float(y[W_ROBOT]),
        "work_on_gap_water_j": float(y[W_GAP]),
        "kinetic_energy_j": float(kinetic),
        "water_kinetic_energy_out_j": float(y[KE_OUT]),
        "drag_loss_j": float(y[E_DRAG]),
        "friction_loss_j": float(y[E_FRICTION]),
        "back_pressure_work_j": float(y[W_BACK]),
        "thrust_loss_j": float(thrust_loss),
        "work_against_weight_j": float(y[W_WEIGHT]),
        "heat_into_cylinder_j": float(y[Q_CYL]),
        "heat_into_tube_j": float(y[Q_TUBE]),
        "blowby_mass_kg": float(leaked),
        "blowby_enthalpy_j": float(y[H_LEAK]),
    }
    if model.gas_dynamic(p):
        area = p.bore_area if p.tail_seal > 0.5 else p.robot_area
        m_air0, e_air0 = ahead.totals(y0, N_BASE)
        m_air, e_air = ahead.totals(y, N_BASE)
        ahead_residual = area * (e_air - e_air0) - (y[W_BACK] + y[H_LEAK] - y[E_AHEAD_OUT])
        residuals.append(ahead_residual)
        ahead_mass = area * m_air0
        out["ahead_energy_change_j"] = float(area * (e_air - e_air0))
        out["ahead_energy_out_j"] = float(y[E_AHEAD_OUT])
        out["ahead_mass_out_kg"] = float(y[M_AHEAD_OUT])
        out["ahead_mass_balance_error"] = float(
            abs(area * (m_air - m_air0) - (leaked - y[M_AHEAD_OUT])) / max(ahead_mass, 1e-300)
        )
        out["ahead_energy_error"] = float(abs(ahead_residual) / scale)
    errors = [float(abs(r) / scale) for r in residuals]
    out["cylinder_energy_error"] = errors[0]
    out["tube_energy_error"] = errors[1]
    out["mechanical_energy_error"] = errors[2]
    out["energy_balance_error"] = max(errors)
    return out


__all__ = ["budgets"]
