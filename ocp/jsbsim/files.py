"""Finding and reading JSBSim aircraft files: the root folder, the aircraft XML, the engine and system
files it names, and an XML tree that remembers the file and line of every element.

The search order follows JSBSim's: an aircraft ``NAME`` is ``ROOT/aircraft/NAME/NAME.xml``; a system
file is looked up in the aircraft folder, its ``Systems``/``systems`` sub-folder, then
``ROOT/systems``; an engine or thruster file in the aircraft folder, its ``Engines`` sub-folder, then
``ROOT/engine``. A name without an extension gets ``.xml``.
"""

from __future__ import annotations

import os
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

from ocp.core.errors import ModelError

ROOT_VARIABLE = "JSBSIM_ROOT"


@dataclass
class Node:
    """One XML element: tag, attributes, text (stripped), children, and where it was read."""

    tag: str
    attrib: dict
    file: str
    line: int
    children: list = field(default_factory=list)
    text: str = ""

    def where(self) -> str:
        return f"{self.file}:{self.line}"

    def error(self, message: str) -> ModelError:
        """A ModelError naming this element, its file and its line."""
        return ModelError(f"JSBSim <{self.tag}> at {self.where()}: {message}")

    def find(self, tag: str) -> Node | None:
        for child in self.children:
            if child.tag == tag:
                return child
        return None

    def findall(self, tag: str) -> list[Node]:
        return [child for child in self.children if child.tag == tag]

    def require(self, tag: str) -> Node:
        child = self.find(tag)
        if child is None:
            raise self.error(f"the element <{tag}> is missing")
        return child

    def lines(self) -> list[str]:
        """The non-empty text lines (JSBSim's data lines)."""
        return [line.strip() for line in self.text.splitlines() if line.strip()]

    def number(self) -> float:
        try:
            return float(self.text.split()[0])
        except (ValueError, IndexError):
            raise self.error(f"expected a number, found '{self.text[:40]}'") from None


def parse(path: Path) -> Node:
    """The XML file at ``path`` as a tree of :class:`Node` with line numbers; a ModelError naming the
    file and line for malformed XML."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Node] = []
    root: list[Node] = []
    texts: list[list[str]] = []
    name = str(path)

    def start(tag, attrib):
        node = Node(tag, dict(attrib), name, parser.CurrentLineNumber)
        if stack:
            stack[-1].children.append(node)
        else:
            root.append(node)
        stack.append(node)
        texts.append([])

    def end(tag):
        node = stack.pop()
        node.text = "".join(texts.pop()).strip()

    def chars(data):
        if texts:
            texts[-1].append(data)

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ModelError(f"cannot read JSBSim file {name}: {exc.strerror}") from None
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        raise ModelError(f"JSBSim file {name}:{exc.lineno}: malformed XML ({exc})") from None
    return root[0]


def jsbsim_root(jsbsim_root: str | os.PathLike | None = None) -> Path:
    """The JSBSim root folder: the ``jsbsim_root`` given, else ``$JSBSIM_ROOT``, else the installed
    ``jsbsim`` package's own folder."""
    if jsbsim_root is None:
        jsbsim_root = os.environ.get(ROOT_VARIABLE) or None
    if jsbsim_root is None:
        try:
            import jsbsim  # only to locate its data folder
        except ImportError:
            raise ModelError(
                "no JSBSim root folder: give jsbsim_root=... (--jsbsim-root DIR on the command line), set "
                f"the environment variable {ROOT_VARIABLE}, install the 'jsbsim' package (pip install "
                "'.[jsbsim]'), or give the path of an aircraft XML file"
            ) from None
        jsbsim_root = jsbsim.get_default_root_dir()
    root = Path(jsbsim_root).expanduser()
    if not (root / "aircraft").is_dir():
        raise ModelError(
            f"JSBSim root folder '{root}' has no 'aircraft' sub-folder; give the folder that holds "
            "aircraft/, engine/ and systems/"
        )
    return root


@dataclass(frozen=True)
class AircraftFiles:
    """Where an aircraft's files are: its XML, its folder and the JSBSim root (None for a bare file)."""

    xml: Path
    folder: Path
    root: Path | None

    def _candidates(self, name: str, folders: list[Path]) -> list[Path]:
        file = name if Path(name).suffix else name + ".xml"
        return [folder / file for folder in folders]

    def resolve(self, name: str, kind: str, node: Node) -> Path:
        """The file that a ``file="name"`` attribute of ``node`` refers to (``kind``: "system",
        "engine" or "model")."""
        folders = [self.folder]
        if kind == "system":
            folders += [self.folder / "Systems", self.folder / "systems"]
            if self.root is not None:
                folders.append(self.root / "systems")
        elif kind == "engine":
            folders.append(self.folder / "Engines")
            if self.root is not None:
                folders.append(self.root / "engine")
        candidates = self._candidates(name, folders)
        for path in candidates:
            if path.is_file():
                return path
        tried = ", ".join(str(p) for p in candidates)
        raise node.error(f"{kind} file '{name}' not found (looked for {tried})")


def locate_aircraft(aircraft: str | os.PathLike, jsbsim_root_folder=None) -> AircraftFiles:
    """The files of ``aircraft``: a name in the JSBSim root's ``aircraft`` folder or a path to an
    aircraft XML file."""
    text = os.fspath(aircraft)
    path = Path(text).expanduser()
    if path.suffix.lower() == ".xml" or os.sep in text or "/" in text:
        if not path.is_file():
            raise ModelError(f"JSBSim aircraft file '{text}' does not exist")
        root = None
        try:
            root = jsbsim_root(jsbsim_root_folder)
        except ModelError:
            root = None
        return AircraftFiles(path.resolve(), path.resolve().parent, root)
    root = jsbsim_root(jsbsim_root_folder)
    xml_path = root / "aircraft" / text / f"{text}.xml"
    if not xml_path.is_file():
        names = sorted(p.name for p in (root / "aircraft").iterdir() if (p / f"{p.name}.xml").is_file())
        raise ModelError(
            f"unknown JSBSim aircraft '{text}' in {root / 'aircraft'}; available: {', '.join(names)}"
        )
    return AircraftFiles(xml_path, xml_path.parent, root)


def load_section(node: Node, files: AircraftFiles, kind: str = "model") -> Node:
    """``node`` itself, or, when it has a ``file`` attribute, the document that file holds with the
    node's own children appended (JSBSim merges the two: local properties override)."""
    name = node.attrib.get("file")
    if not name:
        return node
    document = parse(files.resolve(name, kind, node))
    merged = Node(document.tag, {**document.attrib, **node.attrib}, document.file, document.line)
    merged.children = document.children + node.children
    merged.text = document.text
    return merged
