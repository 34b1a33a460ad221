"""Subcommands of the ``ocp`` CLI, and the argument helpers they share."""
