"""MuJoCo's C entry points, for compiled (numba) code that steps the simulation without Python.

The library is the one that the ``mujoco`` bindings themselves loaded (same file, so the same
process-wide instance): ``MjModel._address`` and ``MjData._address`` are valid pointers into it.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco


def _library() -> ctypes.CDLL:
    here = os.path.dirname(mujoco.__file__)
    exact = os.path.join(here, f"libmujoco.so.{mujoco.__version__}")
    candidates = [exact] if os.path.exists(exact) else sorted(glob.glob(os.path.join(here, "libmujoco.so*")))
    candidates += sorted(glob.glob(os.path.join(here, "libmujoco*.dylib")))
    if not candidates:
        raise ImportError(f"no libmujoco shared library beside {mujoco.__file__}; the compiled engine needs it "
                          f"(use engine='python' instead)")
    return ctypes.CDLL(candidates[0])


_lib = _library()
_vp, _int = ctypes.c_void_p, ctypes.c_int

mj_step1 = _lib.mj_step1
mj_step1.argtypes, mj_step1.restype = [_vp, _vp], None
mj_step2 = _lib.mj_step2
mj_step2.argtypes, mj_step2.restype = [_vp, _vp], None
#: mj_objectVelocity(m, d, objtype, objid, res[6], flg_local): [angular, linear] velocity.
mj_objectVelocity = _lib.mj_objectVelocity
mj_objectVelocity.argtypes, mj_objectVelocity.restype = [_vp, _vp, _int, _int, _vp, _int], None
MJOBJ_BODY = int(mujoco.mjtObj.mjOBJ_BODY)
