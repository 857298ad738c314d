"""What a viewer sees between the ends of a morph, measured on its frames.

A morph is given as plain arrays: ``frames`` ``(T, M, 2)`` with vertex k
corresponding across all frames, their times ``ts`` ``(T,)`` (the first and
last frames are the ends), and a :class:`ContourLayout` saying which rows form
which contour (by default the whole array is one closed contour).  Nothing
here depends on how the frames were made, so the same figures can be taken
of any morphing method.

- :func:`spin_deg`: how far the shape turns beyond the turn its ends ask for;
- :func:`turning_overshoot`: wobbles, kinks and curls that neither end has;
- :func:`crossing_frames`: frames whose outline crosses itself, whose
  contours meet, or whose holes have left their parents;
- :func:`folded_triangles`: triangles of a deforming mesh turned inside out;
- :func:`jerk_ratio`: vertices that jump rather than move;
- :func:`report` gathers them into a :class:`MorphReport`, and
  :func:`format_report` prints one.
"""


from shapemorph.measures.crossing import crossing_frames, folded_triangles
from shapemorph.measures.layout import ContourLayout, contour_layout
from shapemorph.measures.pacing import jerk_ratio, step_ratios
from shapemorph.measures.report import MorphReport, format_report, report
from shapemorph.measures.turning import end_turn_deg, rotation_deg, spin_deg, total_turning, turning_excess, turning_overshoot

__all__ = [
    "ContourLayout",
    "MorphReport",
    "contour_layout",
    "crossing_frames",
    "end_turn_deg",
    "folded_triangles",
    "format_report",
    "jerk_ratio",
    "report",
    "rotation_deg",
    "spin_deg",
    "step_ratios",
    "total_turning",
    "turning_excess",
    "turning_overshoot",
]
