"""``simulate -o DIR``: the per-set table as JSON, the interlink plot and the frames.

Frames are MuJoCo's own offscreen rendering when a GL backend works (``MUJOCO_GL=egl``,
set by the CLI before MuJoCo is imported, or ``osmesa``); otherwise the project's renderer
(:func:`domain.render.draw_state`) draws the validator's state at each set end with the
sim's centrelines over it, dashed. :class:`FrameWriter` says which one it used.
"""

from __future__ import annotations

import io
import json
import logging
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from domain.atomic import write_bytes_atomic
from domain.model import Problem
from domain.validate import Report
from tamp.sim.model import SimModel
from tamp.sim.report import SimReport
from tamp.sim.scene import FRAME_SIZE

log = logging.getLogger(__name__)


class FrameWriter:
    """The ``on_set_end`` hook of :func:`tamp.sim.run.simulate_plan` that writes
    ``DIR/frames/set_K.png`` (K = −1 the initial state)."""

    def __init__(self, out: Path, problem: Problem, validator: Report) -> None:
        self.dir = out / "frames"
        self.problem = problem
        self.validator = validator
        self.renderer: Any = None
        self.backend = ""
        self.files: list[Path] = []

    def __call__(self, k: int, sim: SimModel) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        path = self.dir / f"set_{k}.png"
        if self.backend != "project renderer":
            try:
                data = self._mujoco_png(sim)
                self.backend = "mujoco offscreen"
            except Exception as exc:  # no GL context: any error of the GL stack
                log.info("offscreen rendering unavailable (%s); the project's renderer draws", exc)
                self.backend = "project renderer"
        if self.backend == "project renderer":
            data = self._project_png(k, sim)
        write_bytes_atomic(path, data)
        self.files.append(path)

    def _mujoco_png(self, sim: SimModel) -> bytes:
        mj = sim.mj
        if self.renderer is None:
            self.renderer = mj.Renderer(sim.model, FRAME_SIZE[1], FRAME_SIZE[0])
        cam = mj.MjvCamera()
        pts = np.vstack([sim.centreline(c) for c in sim.scene.layouts])
        cam.lookat[:] = (pts.min(axis=0) + pts.max(axis=0)) / 2
        cam.distance = 1.6 * float(np.ptp(pts, axis=0).max()) + 0.5
        cam.azimuth, cam.elevation = -60.0, -20.0
        self.renderer.update_scene(sim.data, camera=cam)
        return _png(self.renderer.render())

    def _project_png(self, k: int, sim: SimModel) -> bytes:
        from domain.render import draw_state

        fig = Figure(figsize=(8, 6), dpi=100)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(projection="3d")
        draw_state(ax, self.problem, self.validator.states[k + 1], labels=False)
        for c in sim.scene.layouts:
            p = sim.centreline(c)
            ax.plot(p[:, 0], p[:, 1], p[:, 2], "k--", lw=1.0)
        ax.set_title(f"after set {k}: project (colour) and MuJoCo (dashed)")
        return _figure_png(fig)

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None


def _png(pixels: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG")
    return buf.getvalue()


def _figure_png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def plot_png(report: SimReport) -> bytes:
    """distance / (length − margin) of every interlink against simulated time, the limit
    at 1, set starts dotted."""
    fig = Figure(figsize=(9, 4.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    t = np.array(report.trace.time)
    for link, r in report.trace.ratios.items():
        ax.plot(t, r, lw=1.2, label=link)
    ax.axhline(1.0, color="red", lw=1.5, label="limit (taut)")
    for start in report.trace.set_starts[1:]:
        ax.axvline(start, color="grey", lw=0.6, ls=":")
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel("interlink distance / usable length")
    ax.set_title(f"{report.problem}: {report.status.value} in MuJoCo")
    if report.trace.ratios:
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return _figure_png(fig)


def write_outputs(out: Path, report: SimReport, data: dict[str, Any], scene_xml: str) -> None:
    """``DIR/simulation.json`` (``data``), ``DIR/interlinks.png``, ``DIR/scene.xml``."""
    out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(data, indent=1, allow_nan=False) + "\n"
    write_bytes_atomic(out / "simulation.json", text.encode())
    write_bytes_atomic(out / "interlinks.png", plot_png(report))
    write_bytes_atomic(out / "scene.xml", scene_xml.encode())
