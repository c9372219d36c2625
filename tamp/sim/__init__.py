"""Plans executed in MuJoCo: ``dlotamp simulate`` (docs/simulation.md).

The scene is built from the problem alone (:mod:`tamp.sim.scene`), the plan is executed as
slow mocap motions with settling (:mod:`tamp.sim.run`) and the result is a
:class:`~tamp.sim.report.SimReport` beside the validator's numbers. MuJoCo is an optional
extra (``pip install 'dlotamp[sim]'``): this package imports it only when a scene is built,
so ``import tamp.sim`` works without it and :func:`require_mujoco` says how to get it.
"""

from __future__ import annotations

from types import ModuleType

DEFAULT_ELEMENTS = 40
"""Elements per cable (``--elements``): the convergence study of docs/simulation.md."""
DEFAULT_SPEED = 0.5
"""Peak speed of a boundary-condition motion (``--speed``) [m/s]; rotations at 2× that in rad/s."""

INSTALL_HINT = "pip install 'dlotamp[sim]'"
"""The install line printed when MuJoCo is missing."""


class MujocoMissing(ImportError):
    """MuJoCo is not importable; the message carries :data:`INSTALL_HINT`."""


def require_mujoco() -> ModuleType:
    """The ``mujoco`` module, or :class:`MujocoMissing` naming the install line."""
    try:
        import mujoco
    except ImportError as exc:
        raise MujocoMissing(
            f"dlotamp simulate needs MuJoCo 3.x ({exc}); install it with: {INSTALL_HINT}"
        ) from None
    return mujoco
