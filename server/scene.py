"""The 3D scene of one dashboard view, built on one viser client.

World frame (viser's default z-up): **ENU**, x = East, y = North, z = Up
(``estimator.replay3d.WORLD_FROM_EARTH``). The estimator's earth axes West/North/Down are drawn
as a labelled triad (x = W red, y = N green, z = D blue), so what the note calls "earth" is on
screen with its own names. Each board is built in body "udb" axes: x = left wing, y = nose,
z = down (its triad: red = left wing, green = nose, blue = down), posed with the run's
R_earth_body at the current time. Boards stand side by side along East, the truth board
(translucent) first; a translucent "ghost" of the truth sits on each variant's board so the
error is visible in place; bench logs get a turntable platter under the truth board.

Nothing here computes attitudes: :mod:`estimator.replay3d` does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt
import viser

from estimator.frames import matrix_to_quat_wxyz
from estimator.replay3d import WORLD_FROM_EARTH, attitude_at, world_wxyz

FloatArray = npt.NDArray[np.float64]
Rgb = tuple[int, int, int]

PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b",
           "#e377c2", "#7f7f7f", "#bcbd22")  # fmt: skip
"""The dashboard's variant colours (web/src/state/permalink.ts ``PALETTE``), in order."""
TRUTH_COLOR = "#b0b0b0"
SPACING_M = 1.6
BOARD_DIMS = (0.7, 1.0, 0.06)  # body x (wing span), y (nose), z (thickness)
HIDDEN_WXYZ = (1.0, 0.0, 0.0, 0.0)
Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class CameraPose:
    """A viewer camera in viser world coordinates (ENU, m): where it is, what it looks at.

    Attributes:
        position: the camera's centre.
        look_at: the orbit point it looks at.
        up_direction: the world direction shown as up (z = Up by default).
    """

    position: Vec3
    look_at: Vec3
    up_direction: Vec3 = (0.0, 0.0, 1.0)

    @classmethod
    def of_client(cls, camera: viser.CameraHandle) -> CameraPose:
        """What a client's camera shows now."""
        return cls(_vec3(camera.position), _vec3(camera.look_at), _vec3(camera.up_direction))

    def close_to(self, other: CameraPose, tol: float = 1e-6) -> bool:
        """Same pose within ``tol`` (m) on every coordinate."""
        mine = (*self.position, *self.look_at, *self.up_direction)
        theirs = (*other.position, *other.look_at, *other.up_direction)
        return all(abs(a - b) <= tol for a, b in zip(mine, theirs, strict=True))

    def apply(self, camera: viser.CameraHandle) -> None:
        """Move a client's camera here (up first: position and look_at keep it)."""
        camera.up_direction = self.up_direction
        camera.position = self.position
        camera.look_at = self.look_at


def _vec3(v: npt.ArrayLike) -> Vec3:
    a = np.asarray(v, dtype=np.float64).reshape(3)
    return (float(a[0]), float(a[1]), float(a[2]))


def default_camera(n_bodies: int) -> CameraPose:
    """South of the row of boards, raised, looking north at the middle: every board in view."""
    # The dashboard's iframe is wide (about 2.7:1): the row's width sets the distance.
    d = max(2.6, 0.55 * SPACING_M * max(n_bodies, 1))
    return CameraPose(position=(0.0, -0.88 * d, 0.48 * d), look_at=(0.0, 0.0, -0.1))


def parse_color(color: str) -> Rgb:
    """``#rrggbb`` -> (r, g, b) ints.

    Raises:
        ValueError: not a ``#rrggbb`` string.
    """
    text = color.strip().lstrip("#")
    if len(text) != 6:
        raise ValueError(f"colour must be #rrggbb, got {color!r}")
    return (int(text[0:2], 16), int(text[2:4], 16), int(text[4:6], 16))


@dataclass(frozen=True)
class BodySpec:
    """One board of a scene.

    Attributes:
        key: stable id within the scene (``run:<id>`` or ``truth``).
        label: shown above the board.
        color: ``#rrggbb``.
        t: (N,) s, the attitude samples' times.
        rows: (N, 9) R_earth_body r0..r8 (NaN rows where unknown).
        kind: ``variant`` or ``truth``.
    """

    key: str
    label: str
    color: str
    t: FloatArray
    rows: FloatArray
    kind: Literal["variant", "truth"] = "variant"

    def wxyz_at(self, when: float) -> FloatArray | None:
        """The board's viewer-world quaternion at ``when``, or ``None`` where unknown."""
        R = attitude_at(self.t, self.rows, when)
        return None if not np.isfinite(R).all() else world_wxyz(R)


@dataclass
class SceneSpec:
    """What a view shows; shared by every client that opens the view.

    Attributes:
        log_id: the log the runs replay.
        bodies: the boards, in slot order (truth first when present).
        turntable: draw a platter under the truth board.
        time_s: the current replay time (set by the dashboard).
        camera: the view's camera: new clients start there; the last camera any client of
            the view reported (so the dashboard can keep it in a permalink).
        dark: draw the view's clients with viser's dark theme.
    """

    log_id: str
    bodies: list[BodySpec]
    turntable: bool = False
    time_s: float = 0.0
    camera: CameraPose | None = None
    dark: bool = False

    @property
    def truth(self) -> BodySpec | None:
        return next((b for b in self.bodies if b.kind == "truth"), None)

    @property
    def t_range(self) -> tuple[float, float]:
        starts = [float(b.t[0]) for b in self.bodies if b.t.size]
        ends = [float(b.t[-1]) for b in self.bodies if b.t.size]
        return (min(starts, default=0.0), max(ends, default=0.0))

    def poses_at(self, when: float) -> dict[str, FloatArray | None]:
        """Every body's viewer quaternion at ``when`` (``None`` where unknown)."""
        return {b.key: b.wxyz_at(when) for b in self.bodies}


def slot_positions(n: int) -> FloatArray:
    """(n, 3) board centres side by side along East, centred on the origin."""
    x = (np.arange(n) - (n - 1) / 2.0) * SPACING_M
    return np.stack([x, np.zeros(n), np.zeros(n)], -1)


@dataclass
class ClientScene:
    """The viser nodes of one view on one client, and how to pose them.

    Attributes:
        frames: body key -> the board's frame node (its ``wxyz`` is the attitude).
        ghosts: variant key -> the truth ghost on that variant's board.
        time_label: the ``t = …`` label.
    """

    client: viser.ClientHandle
    frames: dict[str, viser.FrameHandle] = field(default_factory=dict)
    ghosts: dict[str, viser.FrameHandle] = field(default_factory=dict)
    time_label: viser.LabelHandle | None = None
    shown_s: float | None = None

    def apply(self, poses: dict[str, FloatArray | None], when: float) -> None:
        """Pose every board for time ``when``, as one atomic update of this client."""
        truth_pose = next((poses[k] for k in poses if k == "truth"), None)
        with self.client.atomic():
            for key, handle in self.frames.items():
                _pose(handle, poses.get(key))
            for handle in self.ghosts.values():
                _pose(handle, truth_pose)
            if self.time_label is not None:
                self.time_label.text = f"t = {when:.3f} s"
        self.shown_s = when

    def shown_wxyz(self) -> dict[str, list[float] | None]:
        """What this client shows: each board's world quaternion (``None`` while hidden)."""
        return {
            key: [float(x) for x in h.wxyz] if h.visible else None for key, h in self.frames.items()
        }

    def clear(self, message: str | None = None) -> None:
        """Remove this view's nodes (when the view is deleted); leave ``message`` instead."""
        self.client.scene.reset()
        self.frames.clear()
        self.ghosts.clear()
        self.time_label = None
        if message:
            self.client.scene.add_label("/closed", message, position=(0.0, 0.0, 0.0))


def _pose(handle: viser.FrameHandle, wxyz: FloatArray | None) -> None:
    if wxyz is None:
        handle.visible = False
        return
    handle.wxyz = wxyz
    handle.visible = True


def build_client_scene(client: viser.ClientHandle, spec: SceneSpec) -> ClientScene:
    """Add the view's nodes to ``client`` and pose them at ``spec.time_s``."""
    scene = client.scene
    n = len(spec.bodies)
    slots = slot_positions(n)
    out = ClientScene(client)
    with client.atomic():
        _add_earth(scene, x=float(slots[0, 0] - SPACING_M) if n else -SPACING_M)
        scene.add_grid("/ground", width=max(4.0, SPACING_M * (n + 2)), height=4.0,
                       position=(0.0, 0.0, -0.7))  # fmt: skip
        truth = spec.truth
        for i, body in enumerate(spec.bodies):
            pos = tuple(float(v) for v in slots[i])
            out.frames[body.key] = _add_board(scene, f"/body{i}", body, pos)
            scene.add_label(f"/label{i}", body.label, position=(pos[0], 0.0, 0.75),
                            anchor="bottom-center")  # fmt: skip
            if truth is not None and body.kind == "variant":
                out.ghosts[body.key] = _add_ghost(scene, f"/ghost{i}", pos)
            if body.kind == "truth" and spec.turntable:
                _add_turntable(scene, f"/body{i}")
        out.time_label = scene.add_label("/time", "", position=(0.0, -1.4, -0.7),
                                         anchor="top-center")  # fmt: skip
        out.apply(spec.poses_at(spec.time_s), spec.time_s)  # same atomic update as the nodes
        (spec.camera or default_camera(n)).apply(client.camera)
    return out


def _add_board(scene: viser.SceneApi, name: str, body: BodySpec, pos: tuple[float, ...]
               ) -> viser.FrameHandle:  # fmt: skip
    """A circuit-board slab in body axes, with a nose marker and the body triad."""
    color = parse_color(body.color)
    opacity = 0.45 if body.kind == "truth" else None
    frame = scene.add_frame(name, axes_length=0.55, axes_radius=0.018, position=pos)
    scene.add_box(f"{name}/board", color=color, dimensions=BOARD_DIMS, opacity=opacity)
    # a nose marker: a pale strip on the board's nose end (body +y)
    scene.add_box(f"{name}/nose", color=(250, 240, 200), opacity=opacity,
                  dimensions=(0.22, 0.16, BOARD_DIMS[2] * 1.2), position=(0.0, 0.42, 0.0))  # fmt: skip
    return frame


def _add_ghost(scene: viser.SceneApi, name: str, pos: tuple[float, ...]) -> viser.FrameHandle:
    """A translucent outline of the true board at a variant's slot."""
    frame = scene.add_frame(name, show_axes=False, position=pos)
    scene.add_box(f"{name}/board", color=parse_color(TRUTH_COLOR), wireframe=True,
                  dimensions=BOARD_DIMS)  # fmt: skip
    return frame


def _add_turntable(scene: viser.SceneApi, parent: str) -> None:
    """A record-player platter under the (truth) board, turning with it: body z is down."""
    scene.add_cylinder(f"{parent}/platter", radius=0.75, height=0.03, color=(40, 40, 40),
                       position=(0.0, 0.0, 0.06))  # fmt: skip
    scene.add_box(f"{parent}/platter_mark", color=(230, 230, 230), dimensions=(0.03, 0.7, 0.01),
                  position=(0.0, 0.37, 0.045))  # fmt: skip


def _add_earth(scene: viser.SceneApi, x: float) -> None:
    """The estimator's earth triad (x = West, y = North, z = Down), labelled, at ``(x, 0, 0)``."""
    wxyz = matrix_to_quat_wxyz(WORLD_FROM_EARTH)
    scene.add_frame("/earth", axes_length=0.6, axes_radius=0.02, position=(x, 0.0, 0.0),
                    wxyz=wxyz)  # fmt: skip
    for name, axis in (("W (x)", (1.0, 0, 0)), ("N (y)", (0, 1.0, 0)), ("D (z)", (0, 0, 1.0))):
        tip = WORLD_FROM_EARTH @ np.array(axis) * 0.7 + np.array([x, 0.0, 0.0])
        scene.add_label(f"/earth_{name[0]}", name, position=tuple(float(v) for v in tip))
