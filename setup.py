"""Build hook for the optional native PackBits speedup.

The extension is optional (the MarkupSafe pattern): without a compiler the
install still succeeds and avalint runs on its numpy/Python fallback.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "avalint.format.codec._packbits",
            sources=["avalint/format/codec/_packbits.c"],
            optional=True,
        )
    ]
)
