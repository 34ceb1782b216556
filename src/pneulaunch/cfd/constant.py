"""The ``constant`` dictionaries of the launch case: the phases' thermophysics (the config's gas
as a perfect gas with the lumped model's R; the medium: water, or in air a perfect gas of its
own), gravity, turbulence and the dynamic mesh."""

from __future__ import annotations

from pathlib import Path

from pneulaunch.cfd.dictionaries import write_dictionary
from pneulaunch.cfd.motion import DYNAMIC_MESH, MOVING_MESH, STATIC_MESH
from pneulaunch.config import LaunchConfig
from pneulaunch.parameters import medium_density
from pneulaunch.physics.gas import UNIVERSAL_GAS_CONSTANT, Gas, get_gas

# OpenFOAM v1912's universal gas constant, N_A k of CODATA 2006 [J/(kmol K)]; pneulaunch's is
# CODATA 2018's 8314.462618, 1.13e-6 lower
OPENFOAM_UNIVERSAL_GAS_CONSTANT = 6.0221417930e26 * 1.3806504e-23


def openfoam_molar_weight(molar_mass: float) -> float:
    """The ``molWeight`` [kg/kmol] that gives OpenFOAM the lumped model's gas constant R = R_u / M
    exactly (``molar_mass`` [kg/mol]): without it the CFD's gas is 1.1e-6 lighter."""
    return molar_mass * 1e3 * OPENFOAM_UNIVERSAL_GAS_CONSTANT / (UNIVERSAL_GAS_CONSTANT * 1e3)


PRESSURE_FLOOR = 100.0  # [Pa] pMin: a launch into a near vacuum (the Lagrange problem) stays above it


def _perfect_gas(species: Gas) -> str:
    """A phase's ``thermophysicalProperties``: ``species`` as a perfect gas (its R exactly, its
    c_p, viscosity and Prandtl number from its conductivity)."""
    prandtl = species.viscosity * species.cp / species.conductivity
    return (
        "thermoType { type heRhoThermo; mixture pureMixture; transport const; thermo hConst; "
        "equationOfState perfectGas; specie specie; energy sensibleInternalEnergy; }\n"
        f"mixture {{ specie {{ molWeight {openfoam_molar_weight(species.molar_mass):.10g}; }} "
        f"thermodynamics {{ Cp {species.cp:.10g}; Hf 0; }} "
        f"transport {{ mu {species.viscosity:.6g}; Pr {prandtl:.6g}; }} }}\n"
    )


def write_constant(case: Path, config: LaunchConfig, turbulence: str, at_rest_first: bool = False) -> None:
    """The ``constant`` dictionaries; ``at_rest_first``: the run starts with the robot at rest,
    on a static mesh (``cfd run`` switches to the moving one when the robot starts)."""
    species = get_gas(config.cylinder.gas)
    write_dictionary(
        case, "constant/g", "uniformDimensionedVectorField", "dimensions [0 1 -2 0 0 0 0];\nvalue (0 0 0);\n"
    )
    if turbulence == "laminar":
        write_dictionary(case, "constant/turbulenceProperties", "dictionary", "simulationType laminar;\n")
    else:
        text = "simulationType RAS;\nRAS { RASModel realizableKE; turbulence on; printCoeffs on; }\n"
        write_dictionary(case, "constant/turbulenceProperties", "dictionary", text)
    # the medium's phase keeps the name "water" for an air launch too (alpha.water, T.water)
    in_air = config.environment.medium == "air"
    text = f"phases (water air);\npMin {PRESSURE_FLOOR:g};\nsigma {0.0 if in_air else 0.07:g};\n"
    write_dictionary(case, "constant/thermophysicalProperties", "dictionary", text)
    write_dictionary(case, "constant/thermophysicalProperties.air", "dictionary", _perfect_gas(species))
    if in_air:  # the air around and ahead of the projectile, a perfect gas of its own
        text = _perfect_gas(get_gas("air"))
    else:
        text = (
            "thermoType { type heRhoThermo; mixture pureMixture; transport const; thermo hConst; "
            "equationOfState rhoConst; specie specie; energy sensibleInternalEnergy; }\n"
            f"mixture {{ specie {{ molWeight 18.0; }} "
            f"equationOfState {{ rho {medium_density(config):.6g}; }} "
            "thermodynamics { Cp 4184; Hf 0; } transport { mu 1.0e-3; Pr 7.0; } }\n"
        )
    write_dictionary(case, "constant/thermophysicalProperties.water", "dictionary", text)
    text = DYNAMIC_MESH % (STATIC_MESH if at_rest_first else MOVING_MESH)
    write_dictionary(case, "constant/dynamicMeshDict", "dictionary", text)
