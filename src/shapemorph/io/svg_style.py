"""SVG styling: stylesheets, the cascade and inheritance.

Only what decides *whether* and *how* an element is drawn is computed: the
properties in :data:`PROPERTIES`.  They come from presentation attributes
(lowest priority), ``<style>`` rules (by specificity, then order) and the
``style`` attribute (highest), ``!important`` declarations above all.
Selectors may be ``*``, a type, ``.class``, ``#id``, compounds of these
(``path.logo``) and descendant or child combinators (``g .a``, ``g > .a``);
rules with other selectors (attributes, pseudo-classes) are ignored with a
note, and so are ``@import`` and other at-rules: nothing is ever fetched.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["INHERITED", "INITIAL", "PROPERTIES", "Rule", "StyleSheet", "computed_style", "parse_declarations",
           "parse_stylesheet"]

#: Properties read from elements, and whether each inherits.
INHERITED = frozenset({"fill", "fill-opacity", "fill-rule", "stroke", "stroke-opacity", "stroke-width",
                       "color", "visibility"})
PROPERTIES = INHERITED | {"display", "opacity"}
INITIAL = {"fill": "black", "fill-opacity": "1", "fill-rule": "nonzero", "stroke": "none",
           "stroke-opacity": "1", "stroke-width": "1", "color": "black", "visibility": "visible",
           "display": "inline", "opacity": "1"}

_COMMENT = re.compile(r"/\*.*?\*/", re.S)
_SIMPLE = re.compile(r"(?:[A-Za-z_*][\w-]*)?(?:[.#][\w-]+)*")


@dataclass(frozen=True)
class Rule:
    """One selector of a stylesheet rule and its declarations."""

    selector: tuple[tuple[str, tuple[str, ...], str | None, str], ...]  # (type, classes, id, combinator)
    specificity: tuple[int, int, int]
    order: int
    declarations: tuple[tuple[str, str, bool], ...]  # (property, value, important)


def parse_declarations(text: str, names=PROPERTIES) -> list[tuple[str, str, bool]]:
    """``[(property, value, important), ...]`` of a ``style`` attribute or rule body, for the properties ``names``."""
    out = []
    for item in _COMMENT.sub("", text).split(";"):
        name, sep, value = item.partition(":")
        if not sep:
            continue
        name, value = name.strip().lower(), value.strip()
        important = False
        if value.lower().endswith("!important"):
            value, important = value[: -len("!important")].strip(), True
        if name in names and value:
            out.append((name, value, important))
    return out


def _compound(text: str) -> tuple[str, tuple[str, ...], str | None] | None:
    if not text or not _SIMPLE.fullmatch(text):
        return None
    m = re.match(r"[A-Za-z_*][\w-]*", text)
    kind = m.group() if m else "*"
    classes = tuple(re.findall(r"\.([\w-]+)", text))
    ids = re.findall(r"#([\w-]+)", text)
    return kind, classes, ids[0] if ids else None


def _selector(text: str) -> tuple[tuple, tuple[int, int, int]] | None:
    tokens = re.sub(r"\s*>\s*", " > ", text.strip()).split()
    parts, combinator = [], " "
    for tok in tokens:
        if tok == ">":
            combinator = ">"
            continue
        comp = _compound(tok)
        if comp is None:
            return None
        parts.append((*comp, combinator))
        combinator = " "
    if not parts or combinator == ">":
        return None
    spec = (sum(p[2] is not None for p in parts), sum(len(p[1]) for p in parts),
            sum(p[0] != "*" for p in parts))
    return tuple(parts), spec


def parse_stylesheet(text: str, start_order: int = 0) -> tuple[list[Rule], list[str]]:
    """The rules of a ``<style>`` sheet, and notes on what was ignored."""
    text = _COMMENT.sub("", text).replace("<![CDATA[", "").replace("]]>", "")
    rules: list[Rule] = []
    notes: list[str] = []
    pos, order = 0, start_order
    while pos < len(text):
        if text[pos].isspace():
            pos += 1
            continue
        if text[pos] == "@":
            end_stmt, brace = text.find(";", pos), text.find("{", pos)
            word = re.match(r"@[\w-]*", text[pos:]).group()
            if brace < 0 or (0 <= end_stmt < brace):
                notes.append(f"the CSS rule {word} is ignored (nothing is fetched)" if word == "@import"
                             else f"the CSS rule {word} is ignored")
                pos = len(text) if end_stmt < 0 else end_stmt + 1
                continue
            pos = _skip_block(text, brace)
            notes.append(f"the CSS block {word} is ignored")
            continue
        brace = text.find("{", pos)
        if brace < 0:
            break
        close = text.find("}", brace)
        close = len(text) if close < 0 else close
        selectors, body = text[pos:brace], text[brace + 1 : close]
        pos = close + 1
        decls = tuple(parse_declarations(body))
        for sel in selectors.split(","):
            parsed = _selector(sel)
            if parsed is None:
                if sel.strip():
                    notes.append(f"the CSS selector {sel.strip()[:40]!r} is not supported; its rule is ignored")
                continue
            rules.append(Rule(parsed[0], parsed[1], order, decls))
            order += 1
    return rules, notes


def _skip_block(text: str, brace: int) -> int:
    depth, pos = 0, brace
    while pos < len(text):
        if text[pos] == "{":
            depth += 1
        elif text[pos] == "}":
            depth -= 1
            if depth == 0:
                return pos + 1
        pos += 1
    return pos


def matches(rule: Rule, node) -> bool:
    """Whether the rule's selector matches ``node`` (which has ``tag``, ``attrib`` and ``parent``)."""
    parts = rule.selector
    if not _matches_compound(parts[-1], node):
        return False
    current, k = node, len(parts) - 1
    while k > 0:
        combinator = parts[k][3]
        k -= 1
        if combinator == ">":
            current = current.parent
            if current is None or not _matches_compound(parts[k], current):
                return False
        else:
            current = current.parent
            while current is not None and not _matches_compound(parts[k], current):
                current = current.parent
            if current is None:
                return False
    return True


def _matches_compound(part, node) -> bool:
    kind, classes, ident, _ = part
    if kind != "*" and kind != node.tag:
        return False
    if ident is not None and node.attrib.get("id") != ident:
        return False
    if classes:
        have = node.attrib.get("class", "").split()
        return all(c in have for c in classes)
    return True




class StyleSheet:
    """The rules of a document's ``<style>`` sheets, indexed by what their last compound needs."""

    def __init__(self, rules: list[Rule]) -> None:
        self._by_id: dict[str, list[Rule]] = {}
        self._by_class: dict[str, list[Rule]] = {}
        self._by_tag: dict[str, list[Rule]] = {}
        self._any: list[Rule] = []
        for rule in rules:
            kind, classes, ident, _ = rule.selector[-1]
            if ident is not None:
                self._by_id.setdefault(ident, []).append(rule)
            elif classes:
                self._by_class.setdefault(classes[0], []).append(rule)
            elif kind != "*":
                self._by_tag.setdefault(kind, []).append(rule)
            else:
                self._any.append(rule)
        self.empty = not rules

    def declared(self, node) -> dict[str, str]:
        """The properties set on ``node``: presentation attributes, then rules, then ``style``."""
        out = {k: v.strip() for k, v in node.attrib.items() if k in PROPERTIES}
        important: dict[str, str] = {}
        if not self.empty:
            candidates = list(self._any) + self._by_tag.get(node.tag or "", [])
            ident = node.attrib.get("id")
            if ident:
                candidates += self._by_id.get(ident, [])
            for c in node.attrib.get("class", "").split():
                candidates += self._by_class.get(c, [])
            hits = sorted({id(r): r for r in candidates if matches(r, node)}.values(),
                          key=lambda r: (r.specificity, r.order))
            for rule in hits:
                for name, value, imp in rule.declarations:
                    (important if imp else out)[name] = value
        style = node.attrib.get("style")
        if style:
            for name, value, imp in parse_declarations(style):
                if imp:
                    important[name] = value
                elif name not in important:
                    out[name] = value
        out.update(important)
        return out


def computed_style(declared: dict[str, str], parent: dict[str, str] | None) -> dict[str, str]:
    """The value of every property in :data:`PROPERTIES`, inherited ones from ``parent``."""
    out = {}
    for name in PROPERTIES:
        value = declared.get(name)
        if value is None or value == "inherit":
            if parent is not None and (name in INHERITED or value == "inherit"):
                value = parent[name]
            else:
                value = INITIAL[name]
        elif value in ("initial", "unset"):
            value = parent[name] if value == "unset" and parent is not None and name in INHERITED else INITIAL[name]
        out[name] = value
    return out
