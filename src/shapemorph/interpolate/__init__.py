"""Path interpolation (Yang & Feng 2009, §3.3): frame polygon ARAP, intrinsic features, baselines."""

from shapemorph.interpolate.baselines import IntrinsicContourInterpolator, linear_frames
from shapemorph.interpolate.arap import FrameInterpolator
from shapemorph.interpolate.intrinsic import FeatureInterpolator

__all__ = [
    "FeatureInterpolator",
    "FrameInterpolator",
    "IntrinsicContourInterpolator",
    "linear_frames",
]
