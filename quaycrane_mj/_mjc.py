"""MuJoCo's C entry points, for compiled (numba) code that steps the simulation without Python.

The library is the one that the ``mujoco`` bindings themselves loaded (same file, so the same
process-wide instance): ``MjModel._address`` and ``MjData._address`` are valid pointers into it.

The functions are declared to numba as external C symbols (``numba.types.ExternalFunction``), not as
ctypes function pointers: compiled code then refers to them by name, resolved when it is loaded,
so the kernels that call MuJoCo can be cached on disk like the others (a ctypes pointer is a
process-specific address, which numba refuses to cache). Pointers travel as ``intp`` (an address).
"""

from __future__ import annotations

import ctypes
import glob
import os

import llvmlite.binding as _llvm
import mujoco
from numba import types as _t


def _library_path() -> str:
    here = os.path.dirname(mujoco.__file__)
    exact = os.path.join(here, f"libmujoco.so.{mujoco.__version__}")
    candidates = [exact] if os.path.exists(exact) else sorted(glob.glob(os.path.join(here, "libmujoco.so*")))
    candidates += sorted(glob.glob(os.path.join(here, "libmujoco*.dylib")))
    if not candidates:
        raise ImportError(f"no libmujoco shared library beside {mujoco.__file__}; the compiled engine needs it "
                          f"(use engine='python' instead)")
    return candidates[0]


_path = _library_path()
_lib = ctypes.CDLL(_path)
_llvm.load_library_permanently(_path)  # makes its symbols visible to numba's JIT linker

_p, _i = _t.intp, _t.int32
#: mj_step1(m, d): positions, velocities (and their sensors), up to the control callback.
mj_step1 = _t.ExternalFunction("mj_step1", _t.void(_p, _p))
#: mj_step2(m, d): actuation, acceleration, constraints, integration.
mj_step2 = _t.ExternalFunction("mj_step2", _t.void(_p, _p))
#: mj_objectVelocity(m, d, objtype, objid, res[6], flg_local): [angular, linear] velocity.
mj_objectVelocity = _t.ExternalFunction("mj_objectVelocity", _t.void(_p, _p, _i, _i, _p, _i))
MJOBJ_BODY = int(mujoco.mjtObj.mjOBJ_BODY)
