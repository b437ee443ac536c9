"""Result files: the metadata registry, crash-safe writing, provenance, layouts.

Every writer and reader of the project takes names, units and long names from
:mod:`.registry`; :mod:`.atomic` writes every file complete or not at all;
:mod:`.provenance` says where a file came from; :mod:`.chunks` is the layout of an
area-map chunk file and :mod:`.readers` the documented readers of the results.
Nothing here computes.
"""

from .readers import open_boundary, open_margin_map, open_outline

__all__ = ["open_boundary", "open_margin_map", "open_outline"]
