"""C identifiers made from names: the generated code's, the FMU's and the compiled trim library's."""

from __future__ import annotations

import re


def c_identifier(text: str) -> str:
    """``text`` as a C identifier: other characters become underscores; never a leading digit or
    underscore (reserved)."""
    ident = re.sub(r"[^0-9A-Za-z_]", "_", text).strip("_")
    if not ident or ident[0].isdigit():
        ident = "m_" + ident
    return ident
