"""The argument parser class of every ``ocp`` command."""

from __future__ import annotations

import argparse
import re

from ocp.core.errors import shorten


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2), like every other user error of the CLI. An argument
    that starts with a minus and a digit (``-3deg``, ``-1e4``, ``-.5``), or is ``-inf`` or ``-nan``,
    is a value, not a flag (the value's own check then says what is wrong with it): no flag of
    ``ocp`` starts with a digit, ``inf`` or ``nan``."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\.?\d|inf|nan)", re.IGNORECASE)

    def error(self, message: str):
        self.exit(
            2, f"{self.prog}: error: {shorten(' '.join(message.split()), 300)} (see '{self.prog} --help')\n"
        )
