"""``python -m pneulaunch``: the same as the ``pneulaunch`` command."""

from pneulaunch.cli import main

main()
