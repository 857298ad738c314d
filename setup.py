"""Build of the optional compiled kernels; everything else is in pyproject.toml.

The extension is optional: without a C compiler the package installs as
pure Python and every caller uses its numpy path (see shapemorph.native).
"""

import sys
from pathlib import Path

from setuptools import Extension, setup

# Same floating-point results as the numpy paths: no fused multiply-add contraction.
# (-fno-fast-math: a CFLAGS=-ffast-math in the environment would change them too.)
_ARGS = ["/fp:precise"] if sys.platform == "win32" else ["-O2", "-ffp-contract=off", "-fno-fast-math", "-std=c99"]

setup(
    ext_modules=[
        Extension(
            "shapemorph._kernels",
            sources=sorted(str(p) for p in Path("src/kernels").glob("*.c")),
            depends=sorted(str(p) for p in Path("src/kernels").glob("*.h")),
            include_dirs=["src/kernels"],
            extra_compile_args=_ARGS,
            optional=True,
        )
    ]
)
