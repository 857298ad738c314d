"""``shapemorph studio``: a local page to pin points, tune the matching, play and export a morph.

The page (``studio.html``, self-contained: no request leaves the machine,
and its Content-Security-Policy lets it talk only to its own server) draws
both shapes with their feature points and matched pairs, and sends every
change to the server (:mod:`~shapemorph.studio.server`), which answers
through the same public API as the command line.
"""

from shapemorph.studio.server import EXPORT_FORMATS, Studio

__all__ = ["EXPORT_FORMATS", "Studio"]
