"""CO2 charges as they are: mostly liquid, at the saturation pressure, cooled by evaporation.

1. What a charge holds. 50 mL at 6 MPa and 20 degC is a compressed liquid: the ideal gas would put
   5.4 g in it (and is refused: the charge is above CO2's saturation pressure), CoolProp's
   reference equation (Span & Wagner) 39 g.
2. An underwater launch from a 2 L bottle with 1.3 kg of CO2 (the minirobot launcher): the real
   model keeps the bottle on the saturation line while liquid boils off; the ideal gas at the
   same 5.73 MPa holds a seventh of the mass and cools far below the triple point.
3. A 12 g cartridge in the air bench launcher: the CO2 expanding in the tube gets cold enough to
   deposit dry ice, a typed outcome (``gas_limit``), not a silent extrapolation; with the tube
   walls holding the gas at 20 degC (``heat_transfer.model = "isothermal"``, the slow-launch
   bound) it launches.

Writes co2_charges.png: the bottle's pressure and temperature on CO2's phase diagram, real and
ideal. Run: .venv/bin/python examples/co2_charges.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import ScalarFormatter

import pneulaunch
from pneulaunch import gastables, model
from pneulaunch.parameters import parameters_from_config
from pneulaunch.physics import gas, realgas

HERE = Path(__file__).resolve().parent
CO2 = ["cylinder.gas=carbon_dioxide"]

print("1. 50 mL of CO2 at 6 MPa and 20 degC")
charge = [*CO2, "cylinder.pressure=6 MPa", "cylinder.volume=50 mL"]
try:
    pneulaunch.load_config(preset="minirobot", overrides=charge)
except pneulaunch.ConfigError as error:
    ideal = 6e6 * 50e-6 / (gas.get_gas("carbon_dioxide").R * 293.15)  # what P V = m R T would hold
    print(f"   ideal gas model: refused ({error}); P V / (R T) = {ideal * 1e3:.1f} g")
config = pneulaunch.load_config(preset="minirobot", overrides=[*charge, "cylinder.gas_model=real"])
mass = model.initial_state(parameters_from_config(config))[model.M_B]
print(f"   real gas model: {mass * 1e3:5.1f} g")

print("\n2. The minirobot from a 2 L bottle at 20 degC")
bottle = [*CO2, "cylinder.volume=2 L"]
runs = {
    "real, 1.3 kg (two-phase)": ["cylinder.gas_model=real", "cylinder.fill_mass=1.3 kg"],
    "ideal, 5.73 MPa": ["cylinder.pressure=5.729 MPa"],
}
results = {}
for label, overrides in runs.items():
    result = pneulaunch.simulate(pneulaunch.load_config(preset="minirobot", overrides=[*bottle, *overrides]))
    results[label] = result
    s = result.summary
    print(
        f"   {label:25s} {s['initial_gas_mass_kg']:6.3f} kg charge, exit {s['exit_velocity_m_s']:5.2f} m/s, "
        f"cylinder at exit {s['cylinder_pressure_at_exit_pa'] / 1e6:5.2f} MPa, "
        f"{s['cylinder_temperature_at_exit_k']:5.1f} K, {s['cylinder_phase_at_exit']}, "
        f"liquid left {s['cylinder_liquid_at_exit_kg']:.3f} kg"
    )
    for warning in result.warnings:
        print(f"      warning: {warning}")

print("\n3. A 12 g cartridge (17 mL) and a 50 g projectile in the air bench launcher")
cartridge = [*CO2, "cylinder.gas_model=real", "cylinder.volume=17 mL", "cylinder.fill_mass=12 g",
             "valve.area=0.2 cm^2", "valve.opening_time=1 ms", "robot.mass=50 g",
             "environment.ahead_model=column"]  # fmt: skip
for heat in ("adiabatic", "isothermal"):
    config = pneulaunch.load_config(
        HERE / "air_bench_launcher.toml", overrides=[*cartridge, f"heat_transfer.model={heat}"]
    )
    result = pneulaunch.simulate(config)
    s = result.summary
    speed = f"{s['exit_velocity_m_s']:.1f} m/s" if result.exited else "-"
    print(f"   {heat:10s}: {result.outcome} ({s['gas_limit'] or 'no limit'}), exit {speed}; {result.reason}")

# the bottle's path on CO2's phase diagram
table = gastables.table("carbon_dioxide")
t_sat = np.linspace(216.6, 304.1, 200)
p_sat = [realgas.saturation(t, table.grid, table.sat)[0] for t in t_sat]
fig, ax = plt.subplots(figsize=(7, 4.5))
ax.semilogy(t_sat, np.array(p_sat) / 1e6, color="0.3", label="saturation line (liquid above, gas below)")
ax.plot(216.592, 0.518, "k^", label="triple point: dry ice below")
ax.plot(304.13, 7.377, "ko", label="critical point")
for (label, result), style in zip(results.items(), ("C0-", "C3--"), strict=True):
    ax.semilogy(
        result["cylinder_temperature"],
        result["cylinder_pressure"] / 1e6,
        style,
        lw=2,
        label=f"bottle, {label}",
    )
ax.yaxis.set_major_formatter(ScalarFormatter())
ax.yaxis.set_minor_formatter(ScalarFormatter())
ax.set_xlabel("cylinder temperature T [K]")
ax.set_ylabel("cylinder pressure P [MPa]")
ax.set_title("A 2 L CO2 bottle launching the minirobot: real against ideal", fontsize=10)
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("co2_charges.png", dpi=120)
print("\nwrote co2_charges.png")
