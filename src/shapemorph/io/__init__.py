"""Reading shapes from files and writing morphs to them.

:func:`read` reads a shape from JSON, CSV, NPY, SVG, images or font glyphs
(:data:`~shapemorph.io.readers.READERS`); :func:`save_morph` (also
:meth:`Morph.save <shapemorph.morph.Morph.save>`) writes a morph as JSON
data, an SVG filmstrip or animation, GIF, APNG, MP4, an HTML player, a
Lottie animation or PNG frames (:data:`~shapemorph.io.writers.WRITERS`);
:func:`write_frames` writes any sequence of shapes, :func:`write_aligned`
the aligned pair (``shapemorph align``).  Every output is written
atomically (:mod:`~shapemorph.io.atomic`).
"""

from shapemorph.io.aligned_writer import check_aligned_output, write_aligned
from shapemorph.io.atomic import check_output_path
from shapemorph.io.base import MAX_INPUT_BYTES
from shapemorph.io.json_writer import match_document, morph_document, write_json
from shapemorph.io.readers import FORMATS, MAX_ELEMENTS, MAX_PIXELS, format_for_path, read
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.save import MAX_FRAMES, check_output, save_format, save_morph
from shapemorph.io.writers import SUPPORTED_OUTPUTS, output_format, output_name, write_frames

__all__ = [
    "FORMATS",
    "MAX_ELEMENTS",
    "MAX_FRAMES",
    "MAX_INPUT_BYTES",
    "MAX_PIXELS",
    "SUPPORTED_OUTPUTS",
    "RenderOptions",
    "check_aligned_output",
    "check_output",
    "check_output_path",
    "format_for_path",
    "frame_times",
    "match_document",
    "morph_document",
    "output_format",
    "output_name",
    "read",
    "save_format",
    "save_morph",
    "write_aligned",
    "write_frames",
    "write_json",
]
