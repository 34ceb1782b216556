"""CFD of the launch with OpenFOAM: a 2D axisymmetric gas-water VOF case with a moving robot.

:mod:`.case` writes a case (from :mod:`.geometry`, :mod:`.dictionaries`, :mod:`.fields` and
:mod:`.metadata`), :mod:`.run` meshes and runs it, :mod:`.log` reads the solver log for both
the run and :mod:`.post`, which reads a run back as a :class:`~pneulaunch.result.Result`;
:mod:`.images` draws the phase field. See ``docs/cfd.md``.
"""
