"""CSS ``<style>`` sheets applied to an SVG tree (CSS 2.1 section 6.4, the cascade).

Parsed with tinycss2 and matched with cssselect2 (as CairoSVG does): type, class, id,
attribute, descendant and child selectors and the rest of CSS Selectors Level 3 that
cssselect2 knows. An invalid selector drops its rule, as CSS asks; at-rules (``@media``,
``@font-face``, ``@import``) are ignored.
"""

from __future__ import annotations

import re

from .xmlsafe import local

#: Selectors that depend on an element's siblings: a streamed read, which holds one layer at a
#: time, cannot match them and reads the whole document instead.
STRUCTURAL = re.compile(r"[+~]|:(?:nth-|first-|last-|only-|empty)", re.IGNORECASE)


def style_texts(root) -> list[str]:
    """The text of every ``<style>`` element of type CSS (the default) under ``root``."""
    out = []
    for el in root.iter():
        if local(el.tag) == "style" and (el.get("type") or "text/css").strip().lower() == "text/css":
            text = "".join(el.itertext())
            if text.strip():
                out.append(text)
    return out


class Stylesheet:
    """The rules of some style sheets, in document order.

    ``match(root)`` gives each element of ``root``'s tree that a rule selects the declarations
    that apply to it, as ``(name, value, important)`` in cascade order: by specificity, then by
    order in the sheets. A caller lays presentation attributes under them, the normal ones over
    those, then the ``style`` attribute, then the important ones.
    """

    def __init__(self, texts: list[str]):
        import cssselect2
        import tinycss2

        self.matcher = cssselect2.Matcher()
        self.rules = 0
        self.structural = False  # a selector that looks at siblings (see STRUCTURAL)
        for text in texts:
            for rule in tinycss2.parse_stylesheet(text, skip_whitespace=True, skip_comments=True):
                if rule.type != "qualified-rule":
                    continue
                try:
                    selectors = cssselect2.compile_selector_list(rule.prelude)
                except cssselect2.SelectorError:
                    continue
                decls = [(d.lower_name, tinycss2.serialize(d.value).strip(), bool(d.important))
                         for d in tinycss2.parse_declaration_list(rule.content, skip_whitespace=True,
                                                                  skip_comments=True)
                         if d.type == "declaration"]
                if not decls:
                    continue
                if STRUCTURAL.search(tinycss2.serialize(rule.prelude)):
                    self.structural = True
                for sel in selectors:
                    if sel.pseudo_element is None:
                        self.matcher.add_selector(sel, decls)
                        self.rules += 1

    def __bool__(self) -> bool:
        return self.rules > 0

    def match(self, root) -> dict:
        """``{element: [(name, value, important), ...]}`` for the elements of ``root``'s tree."""
        import cssselect2

        out = {}
        if not self.rules:
            return out
        for wrapper in cssselect2.ElementWrapper.from_xml_root(root).iter_subtree():
            hits = self.matcher.match(wrapper)
            if hits:
                hits.sort(key=lambda h: (h[0], h[1]))
                out[wrapper.etree_element] = [d for h in hits for d in h[3]]
        return out
