"""Reading DualSPHysics XML with line numbers, strict element and attribute checks.

Everything that touches lxml for case files lives in this package. The helpers here give every
value its type and every mistake a message with file, line and element:

* attributes whose value starts with ``#`` are expressions (:mod:`sphflex.cases.expr`);
* attributes ``comment``, ``units_comment`` and any attribute or element whose name starts with
  ``_`` are comments and ignored (DualSPHysics' own convention);
* an unknown element or attribute is an error that lists the accepted names.
"""
from __future__ import annotations

import math
import os

from lxml import etree

from ..errors import CaseError, Where
from .expr import ExprError, evaluate

COMMENT_ATTRS = frozenset({"comment", "units_comment"})
#: integers a case gives (mk numbers, counts) are stored as int32 downstream
INT32_MAX = 2 ** 31 - 1


def parse_file(path: str):
    """Parse ``path`` into an lxml tree; missing files and malformed XML raise :class:`CaseError`."""
    if not os.path.exists(path):
        raise CaseError("case file not found", Where(file=path))
    if os.path.isdir(path):
        raise CaseError("is a directory, not a case file", Where(file=path))
    parser = etree.XMLParser(remove_blank_text=False, resolve_entities=False, no_network=True)
    try:
        with open(path, "rb") as fh:
            text = fh.read()
        root = etree.fromstring(text, parser)
    except etree.XMLSyntaxError as exc:
        line = exc.lineno if getattr(exc, "lineno", None) else None
        msg = exc.msg if getattr(exc, "msg", None) else str(exc)
        raise CaseError(f"malformed XML: {msg}", Where(file=path, line=line)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read file: {exc}", Where(file=path)) from None
    return root, text.decode("utf-8", errors="replace")


class Reader:
    """Typed access to the elements of one case file, with its variables for expressions."""

    def __init__(self, path: str, variables: dict | None = None):
        self.path = path
        self.variables = {} if variables is None else variables
        #: names that <setvar> may not change: <newvarcte> ones and GenCase's own (Dp, H, ...)
        self.constant_names = set()

    # -- locations -------------------------------------------------------------------------
    def where(self, el) -> Where:
        return Where(file=self.path, line=getattr(el, "sourceline", None), element=el.tag)

    def error(self, el, message, accepted=None) -> CaseError:
        return CaseError(message, self.where(el), accepted)

    # -- structure -------------------------------------------------------------------------
    @staticmethod
    def is_element(node) -> bool:
        return isinstance(node.tag, str) and not node.tag.startswith("_")

    def children(self, el, allowed=None):
        """Child elements of ``el`` in document order; unknown tags raise an error."""
        out = []
        for ch in el:
            if not self.is_element(ch):
                continue
            if allowed is not None and ch.tag not in allowed:
                raise self.error(ch, f"unknown element inside <{el.tag}>", sorted(allowed))
            out.append(ch)
        return out

    def child(self, el, tag, required=False):
        found = [c for c in el if self.is_element(c) and c.tag == tag]
        if len(found) > 1:
            raise self.error(found[1], f"<{tag}> is given more than once inside <{el.tag}>")
        if not found:
            if required:
                raise self.error(el, f"missing required element <{tag}>")
            return None
        return found[0]

    def check_attrs(self, el, allowed=()):
        allowed = set(allowed)
        for name in el.attrib:
            if name in COMMENT_ATTRS or name.startswith("_") or name in allowed:
                continue
            raise self.error(el, f"unknown attribute {name!r}", sorted(allowed) or ["(none)"])

    # -- values ----------------------------------------------------------------------------
    def expr(self, el, text, what):
        try:
            return evaluate(text, self.variables)
        except ExprError as exc:
            raise self.error(el, f"{what}: cannot evaluate {text!r}: {exc}") from None

    def num(self, el, name, default=None, required=None):
        """A float attribute (literal or ``#expression``)."""
        raw = el.get(name)
        if raw is None:
            if required or (required is None and default is None):
                raise self.error(el, f"missing required attribute {name!r}")
            return default
        return self.value(el, raw, f"attribute {name!r}")

    def value(self, el, raw, what):
        """A finite float: a literal, ``true``/``false`` or a ``#expression``."""
        text = raw.strip()
        if text.startswith("#"):
            v = self.expr(el, text[1:], what)
        else:
            low = text.lower()
            if low in ("true", "false"):
                return 1.0 if low == "true" else 0.0
            try:
                v = float(text)
            except ValueError:
                hint = " (an empty value)" if not text else f" (write '#{text}' for an expression)"
                raise self.error(el, f"{what} = {raw!r} is not a number{hint}") from None
        if not math.isfinite(v):
            raise self.error(el, f"{what} = {raw!r} is not a finite number")
        return v

    def int_(self, el, name, default=None, required=None, choices=None, low=None, high=None):
        """An integer attribute; ``low``/``high`` (inclusive) bound it, and it always fits an int32."""
        v = self.num(el, name, default, required)
        if v is None:
            return None
        if float(v) != int(v):
            raise self.error(el, f"attribute {name!r} must be an integer, got {v!r}")
        v = int(v)
        lo = -INT32_MAX if low is None else low
        hi = INT32_MAX if high is None else high
        if choices is None and not lo <= v <= hi:
            raise self.error(el, f"attribute {name!r} = {v} is out of range {lo}..{hi}")
        if choices is not None and v not in choices:
            raise self.error(el, f"attribute {name!r} = {v} is not a valid choice", choices)
        return v

    def bool_(self, el, name, default=None, required=None):
        raw = el.get(name)
        if raw is None:
            if required:
                raise self.error(el, f"missing required attribute {name!r}")
            return default
        text = raw.strip().lower()
        if text in ("true", "1", "yes"):
            return True
        if text in ("false", "0", "no"):
            return False
        if text.startswith("#"):
            return self.expr(el, raw.strip()[1:], f"attribute {name!r}") != 0
        raise self.error(el, f"attribute {name!r} = {raw!r} is not a boolean", ["true", "false", "1", "0"])

    def str_(self, el, name, default=None, required=False, choices=None):
        raw = el.get(name)
        if raw is None:
            if required:
                raise self.error(el, f"missing required attribute {name!r}")
            return default
        if choices is not None and raw.strip().lower() not in choices:
            raise self.error(el, f"attribute {name!r} = {raw!r} is not a valid choice", sorted(choices))
        return raw.strip()

    def xyz(self, el, default=0.0, required=False):
        """The ``x``, ``y``, ``z`` attributes of ``el`` as a tuple of floats."""
        self.check_attrs(el, ("x", "y", "z"))
        d = None if required else default
        return tuple(self.num(el, k, d, required) for k in ("x", "y", "z"))

    def text(self, el):
        return (el.text or "").strip()

    def raw_tree(self, el):
        """Keep an element we only carry: tag, evaluated attributes, children, line."""
        attrs = {}
        for k, v in el.attrib.items():
            if k in COMMENT_ATTRS or k.startswith("_"):
                continue
            s = v.strip()
            if s.startswith("#"):
                attrs[k] = self.value(el, s, f"attribute {k!r}")
            else:
                try:
                    attrs[k] = float(s)
                except ValueError:
                    attrs[k] = s
                    continue
                if not math.isfinite(attrs[k]):
                    raise self.error(el, f"attribute {k!r} = {v!r} is not a finite number")
        node = {"tag": el.tag, "line": el.sourceline, "attrs": attrs,
                "children": [self.raw_tree(c) for c in self.children(el)]}
        txt = self.text(el)
        if txt:
            node["text"] = txt
        return node
