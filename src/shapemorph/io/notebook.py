"""Notebook display: a morph as the inline HTML player (``Morph._repr_html_``, :func:`player`)."""

from __future__ import annotations

import dataclasses

from shapemorph.io.html_writer import player_html, player_iframe
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.save import MorphFrames

__all__ = ["NOTEBOOK_FRAMES", "NOTEBOOK_SIZE", "Player", "morph_html", "player"]

#: Frames and picture size of the player a notebook shows for a bare ``Morph``.
NOTEBOOK_FRAMES = 50
NOTEBOOK_SIZE = (320, 320)


def morph_html(morph, *, frames: int = NOTEBOOK_FRAMES, easing: str = "linear", loop: str = "forward",
               options: RenderOptions | None = None, **render) -> str:  # noqa: ANN001 - a Morph
    """The self-contained HTML player of ``morph`` in a sandboxed ``<iframe srcdoc>``, for inline display.

    Nothing is fetched (the page's security policy forbids it) and every
    player lives in its own frame, so several on one page never share ids,
    scripts or state.  :func:`player` shows one with other settings.

    Parameters
    ----------
    morph : Morph
    frames : int, optional
        Frames of the animation, both ends included.
    easing, loop : str, optional
        As for :meth:`Morph.save <shapemorph.morph.Morph.save>`.
    options : RenderOptions, optional
        Drawing options (default: :data:`NOTEBOOK_SIZE`, the inputs' paints).
    **render
        Fields of :class:`~shapemorph.io.render.RenderOptions` overriding
        ``options`` (``size``, ``fps``, ``fill``, ``stroke``, ``stroke_width``,
        ``background``).

    Returns
    -------
    str
        One ``<iframe>`` element.
    """
    options = dataclasses.replace(options or RenderOptions(size=NOTEBOOK_SIZE), **render)
    ts = frame_times(frames, easing, loop)
    page = player_html(MorphFrames(morph, ts), ts, options, title=repr(morph))
    return player_iframe(page, options)


@dataclasses.dataclass(frozen=True)
class Player:
    """An inline player a notebook displays (its ``_repr_html_`` is :attr:`html`)."""

    html: str

    def _repr_html_(self) -> str:
        return self.html


def player(morph, **options) -> Player:  # noqa: ANN001 - a Morph
    """The player of ``morph`` with other settings, e.g. ``player(m, frames=80, size=(480, 320), fill="tomato")``.

    Takes the options of :func:`morph_html`; the last expression of a cell shows it.
    """
    return Player(morph_html(morph, **options))
