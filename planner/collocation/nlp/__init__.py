"""The collocation NLP: the problem's structure, its scaling, the per-point kernels, their
compiled form, the assembly with exact derivatives, and the transcription that lays
them over the mesh.

- :mod:`.structure`: :class:`Structure` (what shapes an NLP, the key of its cache) and
  :class:`Layout` (where each variable, parameter and constraint sits).
- :mod:`.scaling`: the variables' scales.
- :mod:`.kernels`: the per-point CasADi functions (effort, defects, interior bounds,
  quadrature, tool targets).
- :mod:`.compiled`: the kernels compiled to a shared library, cached on disk.
- :mod:`.blocks`: assembly of kernels applied at many places, with exact derivatives.
- :mod:`.transcription`: :func:`build_nlp`, :class:`BuiltNLP`.
"""

from planner.collocation.nlp.structure import Layout, Structure, structure_of
from planner.collocation.nlp.transcription import BuiltNLP, build_nlp, is_built

__all__ = ["BuiltNLP", "Layout", "Structure", "build_nlp", "is_built", "structure_of"]
