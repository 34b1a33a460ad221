"""README.md documents every command's flags and every model: its generated parts match the parser
and the registry, and the flags its quick-reference table names exist."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ocp.cli import reference
from ocp.cli.app import build_parser

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture(scope="module")
def readme() -> str:
    if not README.is_file():
        pytest.skip("README.md is not beside the tests (an installed copy of the tests)")
    return README.read_text(encoding="utf-8")


def _between(text: str, start: str, end: str) -> str:
    _, _, rest = text.partition(start)
    assert rest, f"README.md has no marker line {start}"
    return start + rest.partition(end)[0] + end


def test_the_command_reference_is_the_parsers(readme):
    assert _between(readme, reference.START, reference.END) == reference.reference(), (
        "README.md's command reference differs from the parser: run python -m ocp.cli.reference --write README.md"
    )


def test_the_model_table_is_the_registrys(readme):
    """Every registered model has its row; each model that loads here has exactly the generated
    one (a model needing an optional package that is missing is only checked to be listed)."""
    table = _between(readme, reference.MODELS_START, reference.MODELS_END).splitlines()
    assert table[2:4] == list(reference.MODELS_HEADER)
    listed = {line.split("`")[1]: line for line in table[4:] if line.startswith("| `")}
    rows = reference.model_rows()
    assert set(listed) == set(rows), "README.md's model table lists other models than the registry"
    for name, row in rows.items():
        if row is not None:
            assert listed[name] == row, (
                f"README.md's row of {name} differs: run python -m ocp.cli.reference --write README.md"
            )


def test_every_flag_of_every_command_is_in_the_reference(readme):
    parser = build_parser()
    commands = reference._subcommands(parser)
    assert set(commands) >= {"models", "simulate", "trim", "linearize", "sweep", "solve", "codegen", "run"}
    for name, sub in commands.items():
        section = readme.split(f"#### `ocp {name}`", 1)[1].split("####", 1)[0]
        for flag in reference.command_flags(sub):
            assert f"`{flag}`" in section, f"ocp {name} {flag} is not in README.md's command reference"


def test_the_quick_table_names_only_real_flags(readme):
    commands = reference._subcommands(build_parser())
    quick = readme.split("## What is there", 1)[1].split("\n\n", 2)[1]
    checked = 0
    for usage in re.findall(r"`ocp ([a-z]+) ([^`]*)`", quick):
        name, rest = usage
        if name not in commands:
            continue
        flags = set(reference.command_flags(commands[name]))
        for flag in re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", rest):
            assert flag in flags, (
                f"README.md's table shows 'ocp {name} {flag}', which the parser does not take"
            )
            checked += 1
    assert checked > 30
