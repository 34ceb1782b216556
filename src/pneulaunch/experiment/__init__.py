"""Experiments: measured launches in, compared with the model and the CFD, calibration.

:mod:`.measurement` reads measured launches into :class:`~.measurement.Measurement` (which
answers like a simulated result), :mod:`.differentiate` gets velocity and acceleration with
their uncertainty, :mod:`.calibrate` fits the model's unknown coefficients to series of shots
and predicts the series it did not train on. See ``docs/experiment.md``.
"""

from pneulaunch.experiment.measurement import (
    Measurement,
    chronograph,
    from_displacement,
    from_pixels,
    read_time_series,
)

__all__ = ["Measurement", "chronograph", "from_displacement", "from_pixels", "read_time_series"]
