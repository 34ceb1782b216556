"""Compare the valve opening laws on the minirobot launcher and plot the tube pressure.

Run: .venv/bin/python examples/compare_valve_laws.py [OUTPUT.png]
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import pneulaunch


def main(output: str = "valve_laws.png") -> None:
    fig, (ax_p, ax_v) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    print(f"{'law':8s} {'start [s]':>10s} {'exit [s]':>9s} {'v_exit [m/s]':>13s} {'peak P [MPa]':>13s}")
    for law in ("instant", "linear", "cosine"):
        config = pneulaunch.load_config(preset="minirobot", overrides=[f"valve.opening_law='{law}'"])
        result = pneulaunch.simulate(config)
        s = result.summary
        print(
            f"{law:8s} {s['start_time_s']:10.4f} {s['exit_time_s']:9.4f} "
            f"{s['exit_velocity_m_s']:13.3f} {s['peak_tube_pressure_pa'] / 1e6:13.4f}"
        )
        ax_p.plot(result["time"], result["tube_pressure"] / 1e6, label=law)
        ax_v.plot(result["time"], result["velocity"], label=law)
    ax_p.set(xlabel="time [s]", ylabel="tube pressure [MPa]")
    ax_v.set(xlabel="time [s]", ylabel="robot velocity [m/s]")
    ax_p.legend()
    fig.savefig(output, dpi=110)
    print(f"wrote {output}")


if __name__ == "__main__":
    main(*sys.argv[1:])
