"""Write the real-gas compressibility table behind the ideal-gas validity warning.

Z = P / (rho R T) of each of pneulaunch's gases on a grid of temperature and pressure, from
CoolProp's reference equations of state (Lemmon et al. for air, Span et al. for nitrogen,
Ortiz-Vega for helium, Span & Wagner for CO2), into
``src/pneulaunch/physics/data/compressibility.json``. pneulaunch reads it at run time without
CoolProp (importing CoolProp takes about 2 s).

Run: .venv/bin/python scripts/ideal_gas_table.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from CoolProp.CoolProp import PropsSI

FLUIDS = {"air": "Air", "nitrogen": "Nitrogen", "helium": "Helium", "carbon_dioxide": "CarbonDioxide"}
TEMPERATURES = [200.0, 225.0, 250.0, 273.15, 293.15, 320.0, 350.0, 400.0, 500.0, 600.0]  # [K]
PRESSURES = [float(p) for p in np.geomspace(1e5, 1e8, 19)]  # [Pa], 0.1 MPa to 100 MPa


def compressibility(fluid: str, pressure: float, temperature: float) -> float | None:
    """Z of ``fluid`` at (pressure [Pa], temperature [K]); None where CoolProp has no fluid
    state (CO2 below its triple point: a solid)."""
    try:
        return float(PropsSI("Z", "P", pressure, "T", temperature, fluid))
    except ValueError:
        return None


def main() -> None:
    table: dict = {"temperature_k": TEMPERATURES, "pressure_pa": PRESSURES, "z": {}}
    for name, fluid in FLUIDS.items():
        table["z"][name] = [[compressibility(fluid, p, t) for p in PRESSURES] for t in TEMPERATURES]
    path = (
        Path(__file__).resolve().parents[1]
        / "src"
        / "pneulaunch"
        / "physics"
        / "data"
        / "compressibility.json"
    )
    table["source"] = "CoolProp " + __import__("CoolProp").__version__ + " (scripts/ideal_gas_table.py)"
    path.write_text(json.dumps(table, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
