"""CO2 charges as they are: mostly liquid, at the saturation pressure, cooled by evaporation.

1. What a charge holds. 50 mL at 6 MPa and 20 degC is a compressed liquid: the ideal gas would put
   5.4 g in it (and is refused: the charge is above CO2's saturation pressure), CoolProp's
   reference equation (Span & Wagner) 39 g.
2. An underwater launch from a 2 L bottle with 1.3 kg of CO2 (the minirobot launcher): the real
   model keeps the bottle on the saturation line while liquid boils off; the ideal gas at the
   same 5.73 MPa holds a seventh of the mass and cools far below the triple point.
3. A 12 g cartridge in the air bench launcher: the CO2 expanding in the tube behind the
   projectile gets cold enough to meet the sublimation line and deposit dry ice; the tube's
   charge is then a homogeneous mixture of vapour and dry ice on that line (wet, on the
   saturation line, above the triple point), and the launch completes. With the tube walls
   holding the gas at 20 degC (``heat_transfer.model = "isothermal"``, the slow-launch bound)
   it stays a gas.

Writes co2_charges.png: the bottle's pressure and temperature on CO2's phase diagram, real and
ideal, and the cartridge's tube. Run: .venv/bin/python examples/co2_charges.py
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
tubes = {}
for heat in ("adiabatic", "isothermal"):
    config = pneulaunch.load_config(
        HERE / "air_bench_launcher.toml", overrides=[*cartridge, f"heat_transfer.model={heat}"]
    )
    result = pneulaunch.simulate(config)
    s, h = result.summary, result.histories
    tubes[heat] = result
    speed = f"{s['exit_velocity_m_s']:.1f} m/s" if result.exited else "-"
    charge = (h["tube_gas_mass"] - h["tube_air_mass"]) / h["tube_gas_volume"]
    quality = [realgas.phase(t, rho, *gastables.table("carbon_dioxide"))[1] for t, rho in
               zip(h["tube_temperature"], charge, strict=True)]  # fmt: skip
    solid = h["tube_temperature"][-1] < 216.592 and quality[-1] < 1.0
    print(
        f"   {heat:10s}: {result.outcome}, exit {speed}; tube down to {min(h['tube_temperature']):.1f} K, "
        f"condensed share up to {1.0 - min(quality):.1%}{', dry ice at the exit' if solid else ''}"
    )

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
tube = tubes["adiabatic"]  # the cartridge's tube: its CO2's partial pressure (the air's by Dalton)
air = tube["tube_air_mass"] * gas.get_gas("air").R * tube["tube_temperature"] / tube["tube_gas_volume"]
ax.semilogy(tube["tube_temperature"], (tube["tube_pressure"] - air) / 1e6, "C2:", lw=2,
            label="tube of the 12 g cartridge: its CO2 (then dry ice)")  # fmt: skip
t_sub = np.linspace(190.0, 216.6, 50)
p_sub = [realgas.saturation(t, table.grid, table.sat)[0] for t in t_sub]
ax.semilogy(t_sub, np.array(p_sub) / 1e6, color="0.6", label="sublimation line")
ax.yaxis.set_major_formatter(ScalarFormatter())
ax.set_ylim(0.01, 12.0)
ax.set_xlabel("temperature T [K]")
ax.set_ylabel("pressure P (absolute) [MPa]")
ax.set_title("CO2 on its phase diagram: a 2 L bottle (real, ideal) and a cartridge's tube", fontsize=10)
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("co2_charges.png", dpi=120)
print("\nwrote co2_charges.png")
