"""What lies ahead of a fast projectile in air: the three `environment.ahead_model`s compared.

The air bench launcher at 20 bar with a 3 cm^2 valve, for projectiles from 0.5 kg to 5 g: the
rigid column, ambient pressure on the face and the gas-dynamic air column (air's default). For
the 10 g projectile it also draws the face pressure against the simple-wave relation
p_a (1 + (kappa - 1)/2 v/a)^(2 kappa/(kappa - 1)), which holds until the wave is back from the
muzzle (the jump back to ambient at the end: the column is solved until the head is 1 % of
its length from the muzzle). Writes ahead_models.png.

Run: .venv/bin/python examples/air_ahead_models.py
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import pneulaunch
from pneulaunch.physics.ahead import simple_wave_pressure

BENCH = Path(__file__).resolve().parent / "air_bench_launcher.toml"
FAST = ["cylinder.pressure=20 bar", "valve.area=3 cm^2", "valve.opening_time=1 ms", "robot.seal_friction=5 N"]
MODELS = ("column", "ambient", "gas_dynamic")

print(f"{'projectile':>10s} {'column [m/s]':>13s} {'ambient [m/s]':>14s} {'gas_dynamic [m/s]':>18s}")
for mass in ("0.5 kg", "50 g", "10 g", "5 g"):
    speeds = []
    for model in MODELS:
        config = pneulaunch.load_config(
            BENCH, overrides=[*FAST, f"robot.mass={mass}", f"environment.ahead_model={model}"]
        )
        speeds.append(pneulaunch.simulate(config).summary["exit_velocity_m_s"])
    print(f"{mass.replace(' ', ''):>10s} {speeds[0]:13.2f} {speeds[1]:14.2f} {speeds[2]:18.2f}")

config = pneulaunch.load_config(
    BENCH,
    overrides=[
        *FAST,
        "robot.mass=10 g",
        "environment.ahead_model=gas_dynamic",
        "solver.output_interval=10 us",
    ],
)
result = pneulaunch.simulate(config)
t, v, face = result["time"], result["velocity"], result["face_pressure"]
sound = math.sqrt(1.4 * 101325.0 / 1.204)
wave = np.array([simple_wave_pressure(101325.0, sound, 1.4, speed) for speed in v])
fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(t * 1e3, face / 1e5, label="gas_dynamic: pressure on the face")
ax.plot(t * 1e3, wave / 1e5, "--", label="simple wave from the projectile's speed")
ax.axhline(1.01325, color="0.6", lw=0.8, label="ambient (the 'ambient' and 'column' face)")
ax.set_xlabel("time t [ms]")
ax.set_ylabel("pressure [bar]")
ax.set_title("10 g projectile, 20 bar: the air ahead in the 1 m bore")
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("ahead_models.png", dpi=120)
print("wrote ahead_models.png")
