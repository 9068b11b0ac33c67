"""Personalized torso skeleton models of scoliosis patients from biplanar radiographs.

Cases, parameters, templates, the fit, phantoms and studies of the torsomorph library,
with NumPy arrays and dicts as results (docs/python.md). Everything here is the compiled
extension `torsomorph._core`; this file only names it `torsomorph`.
"""

from . import _core
from ._core import *  # noqa: F401,F403
from ._core import __version__  # noqa: F401

for _name in dir(_core):
    _obj = getattr(_core, _name)
    if not _name.startswith("_") and hasattr(_obj, "__module__"):
        try:
            _obj.__module__ = __name__  # torsomorph.Case rather than torsomorph._core.Case
        except (AttributeError, TypeError):
            pass
del _name, _obj
