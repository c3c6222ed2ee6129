"""The compiled twin's one cache site: what numba froze into its cached machine code, checked, and the recompile.

numba caches each kernel's machine code beside its source (``__pycache__``), checked against that one
file only. It does not see a change in the globals a kernel froze (the offsets of ``layout``'s named
layouts, ``pcc``'s sinc series, ``tree``'s joint types) nor in another file whose kernels it compiled in
(``law`` and ``step`` carry copies of ``dynamics``). ``LAYOUT_SIGNATURE`` is one checksum of all of them:
the layouts, the series and the source of every file of this package that kernels read;
``compiled_layout_signature()`` returns it as it was when its machine code was compiled. Where the two
differ, ``recompile_if_stale`` recompiles every kernel of the package (``KERNELS``): the reduced
plant's (``compiled.vehicle.compiled_vehicle``) and the controller's (``warm_up``) entries both check here.
"""

import sys
import zlib
from pathlib import Path

from numba import njit
from numba.core.dispatcher import Dispatcher

from smors_drake.compiled import dynamics, law, step, tree
from smors_drake.layout import CONTROL_CONFIG, REDUCED_STATE, REFERENCE
from smors_drake.pcc import SERIES_THRESHOLD, SINC_D1_SERIES, SINC_D2_SERIES, SINC_SERIES

KERNEL_MODULES = (dynamics, law, step)
LAYOUT_SIGNATURE = zlib.crc32(repr((
    REDUCED_STATE.signature(), REFERENCE.signature(), CONTROL_CONFIG.signature(), SINC_SERIES, SINC_D1_SERIES,
    SINC_D2_SERIES, SERIES_THRESHOLD, tuple(Path(m.__file__).read_text() for m in (tree, *KERNEL_MODULES)))).encode())


@njit(cache=True)
def compiled_layout_signature():
    """LAYOUT_SIGNATURE as it was when this machine code was compiled."""
    return LAYOUT_SIGNATURE


# every kernel of the package, as (module, name): each njit function defined in a kernel module, and the
# signature above (found, not listed by hand, so that a new kernel cannot be left out of the recompile)
KERNELS = tuple((module, name) for module in (*KERNEL_MODULES, sys.modules[__name__])
                for name, obj in vars(module).items()
                if isinstance(obj, Dispatcher) and obj.py_func.__module__ == module.__name__)


def recompile_if_stale() -> None:
    """Recompile every kernel (``KERNELS``) when the machine code in numba's cache was built for another
    ``LAYOUT_SIGNATURE``: numba freezes globals and the code of other files into its cache and does not see
    them change. A kernel not yet loaded in this process has its cache emptied (numba's ``recompile``
    flushes it), so it compiles afresh at its first use."""
    if compiled_layout_signature() != LAYOUT_SIGNATURE:
        for module, name in KERNELS:
            getattr(module, name).recompile()


def warm_up() -> None:
    """Compile, or load from numba's cache, the control law's entry points for the argument types the
    controller passes (C-contiguous 1-D int64/float64 arrays), without calling them.

    A cache compiled for other layouts, series coefficients or kernel code is detected by the signature
    and recompiled (``recompile_if_stale``). A process that forks workers (sweeps) calls this first, so
    that the workers inherit the machine code.
    """
    from numba import types

    here = Path(__file__).parent / "__pycache__"
    if not any(here.glob("law.control_law-*.nbi")):
        print("smors: compiling the controller (numba; once per installation, about a minute; cached afterwards)",
              file=sys.stderr, flush=True)
    recompile_if_stale()
    f1, i1, f = types.float64[::1], types.int64[::1], types.float64
    law.control_law.compile((i1, f1, f1, f1, f1, f))
    law.control_law_from_plant.compile((i1, f1, f1, i1, f1, f1, f))
    law.allocation.compile((i1, f1, f1, f1, f1, f))
    dynamics.reduced_from_plant.compile((i1, f1))
