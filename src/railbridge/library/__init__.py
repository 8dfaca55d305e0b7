"""Named reference data with sources: built-in trains, EN 1991-2 load models, train files.

Examples
--------
>>> from railbridge import library
>>> library.get_train("ICE2").n_axles
56
>>> library.hslm_a(1).length
397.525
"""

from .catalog import describe, get_train, hslm_a, hslm_offsets, lm71, train_names
from .train_file import load_train_file, train_from_dict

__all__ = [
    "train_names",
    "get_train",
    "hslm_a",
    "hslm_offsets",
    "lm71",
    "describe",
    "load_train_file",
    "train_from_dict",
]
