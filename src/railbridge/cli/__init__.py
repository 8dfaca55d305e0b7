"""Command-line interface: ``railbridge run | sweep | study | report | check | fleet | plot | compare | info |
trains | signature | example``.

The CLI only parses arguments, calls the public functions and prints; all mechanics live in
the library.  Exit codes: 0 success, 1 failure of the computation, 2 bad input.

One module per command or family of commands; each imports its heavy modules (numba kernels,
scipy, xarray, matplotlib, dask) inside the command function, so that `--help`, `--version`
and input validation stay instant:

=============  ==========================================================================
``main``       the parser of every command and :func:`main` (options, dispatch, exit codes)
``common``     what the commands share: exit codes, progress, output checks, located refusals
``run``        ``run`` and ``sweep``
``study``      ``study``
``check``      ``check``
``fleet``      ``fleet``
``info``       ``info``
``trains``     ``trains``, ``signature`` and ``example``
``figures``    ``plot``, ``compare`` and ``report``
=============  ==========================================================================
"""

from __future__ import annotations

from .main import build_parser, main

__all__ = ["build_parser", "main"]
