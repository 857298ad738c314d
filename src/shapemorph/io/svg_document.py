"""Loading an SVG document safely: bytes, compression, encoding, XML.

Safety
    The file is read within :data:`~shapemorph.io.base.MAX_INPUT_BYTES`; a
    gzip-compressed one (``.svgz``) is inflated only up to that many bytes, so
    a gzip bomb stops there.  The XML is parsed with expat into a light tree
    of at most ``max_elements`` elements; a document that declares entities
    (``<!ENTITY``: external entities, the "billion laughs") is refused as soon
    as the declaration is seen, and no external DTD, entity or file is ever
    opened.
Encoding
    UTF-8 (the default), UTF-16 and UTF-32 with or without a byte-order mark,
    and any encoding Python knows that the XML declaration names
    (``encoding="ISO-8859-1"``, ``"windows-1252"``, ``"Shift_JIS"``...).  Bytes
    that are not valid in the encoding are an error naming their offset.
"""

from __future__ import annotations

import codecs
import re
import zlib
from xml.parsers import expat

from shapemorph.errors import InputFileError, InputLimitError
from shapemorph.io.base import MAX_INPUT_BYTES

__all__ = ["MAX_ELEMENTS", "SHAPES", "Document", "Node", "decode_document", "drawn_size", "inflate", "load_document",
           "parse_document"]

#: Most elements read from one file, and most element instances a drawing may
#: expand to through ``<use>``: it bounds the time (about 10 s) and memory (about 0.3 GB).
MAX_ELEMENTS = 100_000

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
_NATIVE = {"utf-8", "utf8", "utf-16", "utf16", "iso-8859-1", "latin-1", "latin1", "us-ascii", "ascii"}
_DECLARATION = re.compile(rb"^(\xef\xbb\xbf)?\s*<\?xml[^>]*?encoding\s*=\s*[\"']([A-Za-z0-9._:-]+)[\"']")
_DECLARATION_TEXT = re.compile(r"^\ufeff?\s*<\?xml[^>]*?\?>")


class Node:
    """One element: its local tag name (None outside the SVG namespace), attributes, children."""

    __slots__ = ("tag", "attrib", "children", "parent", "text", "line", "ordinal")

    def __init__(self, tag: str | None, attrib: dict[str, str], parent: "Node | None", line: int) -> None:
        self.tag = tag
        self.attrib = attrib
        self.children: list[Node] = []
        self.parent = parent
        self.text: list[str] = []
        self.line = line
        self.ordinal = 0  # 1-based position among the elements of its tag, in document order


class Document:
    """A parsed SVG file: its root element, its elements by id (the first of each), and its style sheets' text."""

    __slots__ = ("root", "ids", "styles", "count")

    def __init__(self, root: Node, ids: dict[str, Node], styles: list[Node], count: int) -> None:
        self.root = root
        self.ids = ids
        self.styles = styles
        self.count = count


def inflate(name: str, data: bytes, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The data, inflated if it is gzip-compressed, within ``max_bytes``."""
    if data[:2] != b"\x1f\x8b":
        return data
    inflater = zlib.decompressobj(16 + zlib.MAX_WBITS)
    try:
        out = inflater.decompress(data, max_bytes + 1)
    except zlib.error as exc:
        raise InputFileError(f"{name}: is a damaged gzip (.svgz) file ({exc})") from None
    if len(out) > max_bytes:
        raise InputLimitError(name, f"decompresses to more than {max_bytes} bytes", "max_bytes", max_bytes)
    if not inflater.eof:
        raise InputFileError(f"{name}: is a truncated gzip (.svgz) file")
    return out


def decode_document(name: str, data: bytes) -> bytes | str:
    """Bytes expat reads as they are (UTF-8, UTF-16, Latin-1, ASCII), or the decoded text."""
    head = data[:4]
    if head.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")) or (len(head) == 4 and (
            head[1:] == b"\x00\x00\x00" or head[:3] == b"\x00\x00\x00")):
        return _decode(name, data, "utf-32")
    m = _DECLARATION.match(data)
    if m is None:
        return data
    declared = m.group(2).decode("ascii").lower()
    if declared in _NATIVE:
        return data
    try:
        codecs.lookup(declared)
    except LookupError:
        raise InputFileError(f"{name}: declares the unknown encoding {declared!r}; save it as UTF-8") from None
    return _decode(name, data, declared)


def _decode(name: str, data: bytes, encoding: str) -> str:
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{name}: is not valid {encoding} text (bad byte at offset {exc.start})") from None
    # The text is handed to expat as UTF-8: drop the declaration that names another encoding.
    return _DECLARATION_TEXT.sub("", text.lstrip("\ufeff"), count=1)


class _Refused(Exception):
    pass


def parse_document(name: str, data: bytes | str, *, max_elements: int = MAX_ELEMENTS) -> Document:
    """The element tree of an SVG document.

    Raises
    ------
    InputFileError
        If the document declares entities, is not well-formed XML or has no
        ``<svg>`` root.
    InputLimitError
        If it holds more than ``max_elements`` elements.
    """
    parser = expat.ParserCreate(namespace_separator="}")
    parser.buffer_text = True
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    root: list[Node] = []
    stack: list[Node] = []
    counts: dict[str, int] = {}
    total = [0]
    problem: list[Exception] = []
    ids: dict[str, Node] = {}
    styles: list[Node] = []

    def refuse(message: str | Exception) -> None:
        problem.append(message if isinstance(message, Exception) else InputFileError(message))
        raise _Refused

    def entity(*args) -> None:
        refuse(f"{name}: declares XML entities (<!ENTITY ...>); refused for safety "
               "(external entities and entity expansion are not supported)")

    def external(*args) -> int:
        refuse(f"{name}: refers to an external entity; refused for safety (nothing is fetched)")
        return 0

    def start(tag: str, attrs: dict[str, str]) -> None:
        total[0] += 1
        if total[0] > max_elements:
            refuse(InputLimitError(name, f"has more than {max_elements} elements", "max_elements", max_elements))
        ns, _, local = tag.rpartition("}")
        local_tag = local if ns in ("", SVG_NS) else None
        attrib = {}
        for key, value in attrs.items():
            kns, _, klocal = key.rpartition("}")
            if kns == "":
                attrib[klocal] = value
            elif kns == XLINK_NS and klocal == "href":
                attrib.setdefault("href", value)
        node = Node(local_tag, attrib, stack[-1] if stack else None, parser.CurrentLineNumber)
        key = local_tag or "?"
        counts[key] = counts.get(key, 0) + 1
        node.ordinal = counts[key]
        if stack:
            stack[-1].children.append(node)
        else:
            root.append(node)
        stack.append(node)
        ident = attrib.get("id")
        if ident is not None and local_tag is not None:
            ids.setdefault(ident.strip(), node)
        if local_tag == "style":
            styles.append(node)

    def end(tag: str) -> None:
        stack.pop()

    def text(data: str) -> None:
        if stack and stack[-1].tag == "style":
            stack[-1].text.append(data)

    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.ExternalEntityRefHandler = external
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = text
    try:
        parser.Parse(data, True)
    except _Refused:
        raise problem[0] from None
    except expat.ExpatError as exc:
        what = expat.ErrorString(exc.code)
        if exc.code == expat.errors.codes.get(expat.errors.XML_ERROR_UNDEFINED_ENTITY):
            what += " (entities are not supported)"
        raise InputFileError(
            f"{name}: is not well-formed XML ({what}; line {exc.lineno}, column {exc.offset + 1})"
        ) from None
    except (ValueError, RecursionError, MemoryError) as exc:
        raise InputFileError(f"{name}: could not be parsed as XML ({type(exc).__name__})") from None
    if not root or root[0].tag != "svg":
        raise InputFileError(f"{name}: has no <svg> root element")
    return Document(root[0], ids, styles, total[0])


def load_document(
    name: str, data: bytes, *, max_elements: int = MAX_ELEMENTS, max_bytes: int = MAX_INPUT_BYTES
) -> Document:
    """Inflate, decode and parse the bytes of an SVG file."""
    return parse_document(name, decode_document(name, inflate(name, data, max_bytes)), max_elements=max_elements)


#: The SVG elements that draw a shape.
SHAPES = frozenset({"path", "rect", "circle", "ellipse", "line", "polyline", "polygon"})
_SKIPPED = frozenset({"defs", "clipPath", "mask", "marker", "pattern", "linearGradient", "radialGradient", "filter",
                      "style", "script", "title", "desc", "metadata", "foreignObject", "text", "image"})


def drawn_size(doc: Document, roots: list[Node]) -> int:
    """How many elements walking ``roots`` would visit, each ``<use>`` copy counted: an upper bound.

    Computed over the tree and its ``<use>`` references once (a use of a
    cycle counts 1), so a file whose uses would expand into billions of
    elements is measured in time linear in its size.
    """
    size: dict[int, int] = {}
    active: set[int] = set()
    for root in roots:
        stack: list[tuple[Node, bool]] = [(root, False)]
        while stack:
            node, done = stack.pop()
            key = id(node)
            if key in size:
                continue
            below = _below(doc, node)
            if done:
                active.discard(key)
                size[key] = 1 + sum(size.get(id(n), 1) for n in below)  # a cycle's member counts 1
                continue
            active.add(key)
            stack.append((node, True))
            # Elements with nothing below (shapes, most of a drawing) count 1 where they are summed.
            stack.extend((n, False) for n in below
                         if (n.children or n.tag == "use") and id(n) not in size and id(n) not in active)
    return sum(size[id(r)] for r in roots)


def _below(doc: Document, node: Node) -> list[Node]:
    if node.tag == "use":
        target = doc.ids.get(node.attrib.get("href", "").strip().lstrip("#"))
        return [target] if target is not None and node.attrib.get("href", "").strip().startswith("#") else []
    if node.tag is None or node.tag in _SKIPPED or node.tag in SHAPES:
        return []
    return node.children
