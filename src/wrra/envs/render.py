"""Drawing the house without a display (matplotlib's Agg canvas), and a pygame window.

:func:`render_world` returns an ``(H, W, 3)`` ``uint8`` image of the walls (door
gaps left open and labelled), the furniture with its class labels, the robot's
trajectory, the robot and the cones of its cameras. :class:`HumanWindow` shows such
frames in a window; pygame is imported only there, and its absence raises
:class:`MissingExtraError` naming the ``render`` extra.
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from wrra.errors import WrraError
from wrra.files import atomic_write_bytes

# A wrra.envs.world.World; not imported, since the world imports this module to draw.
World = Any

__all__ = [
    "MAX_IMAGE_SIDE",
    "MIN_LABEL_PX_PER_M",
    "HumanWindow",
    "MissingExtraError",
    "image_size",
    "render_episode",
    "render_world",
    "save_png",
]

#: Largest width or height of a drawn image, in pixels (8192² RGBA is 256 MiB).
MAX_IMAGE_SIDE = 8192
#: Labels are drawn only at this scale or finer: below it they could not be read, and
#: thousands of unreadable texts would dominate the drawing time.
MIN_LABEL_PX_PER_M = 12.0
#: Lines of the semantic-map panel; the rest are summarised in one line.
MAX_PANEL_LINES = 40
_PAD_M = 0.4
_TITLE_M = 0.5

_ROOM_FILL = "#f4f1ea"
_WALL = "#333333"
_OBJECT = "#c9a66b"
_ROBOT = "#2b6cb0"
_OBJECT_CONE = "#48bb78"
_DOOR_CONE = "#ed8936"
_TRAJECTORY = "#e53e3e"


class MissingExtraError(WrraError, ImportError):
    """An optional dependency is missing; the message names the extra to install."""


def image_size(world: World, width: int) -> tuple[int, int]:
    """The ``(width, height)`` in pixels of :func:`render_world`'s image of ``world``.

    Raises:
        ValueError: ``width`` is not an integer in [64, :data:`MAX_IMAGE_SIDE`], or the
            house's aspect ratio makes the height exceed :data:`MAX_IMAGE_SIDE`.
    """
    if isinstance(width, bool) or not isinstance(width, int) or not 64 <= width <= MAX_IMAGE_SIDE:
        raise ValueError(
            f"render_world: width must be an integer in [64, {MAX_IMAGE_SIDE}], got {width!r}"
        )
    b = world.geometry.bounds
    span_x, span_y = b.width + 2 * _PAD_M, b.height + 2 * _PAD_M
    height = max(64, round(width * (span_y + _TITLE_M) / span_x))
    if height > MAX_IMAGE_SIDE:
        raise ValueError(
            f"render_world: the house is {span_y / span_x:.1f} times taller than wide, so "
            f"{width} pixels wide makes it {height} high (more than {MAX_IMAGE_SIDE}); "
            "choose a smaller width"
        )
    return width, height


def render_world(
    world: World,
    width: int = 640,
    *,
    title: str | None = None,
    cones: bool = True,
    trajectory: bool = True,
    labels: bool = True,
) -> np.ndarray:
    """Draw ``world`` as an ``(H, W, 3)`` ``uint8`` image ``width`` pixels wide.

    The drawing time grows linearly with the house: rooms, walls and objects are
    drawn as one collection each.

    Args:
        world: The world to draw.
        width: Image width in pixels, 64 to :data:`MAX_IMAGE_SIDE`; the height follows
            the house's aspect ratio and is bounded the same way.
        title: Text above the plan (the layout's name and the robot's room if None).
        cones: Draw the cameras' fields of view.
        trajectory: Draw the path driven so far.
        labels: Write room names, object classes and door ids (only at
            :data:`MIN_LABEL_PX_PER_M` pixels per metre or more, where they are legible).

    Raises:
        ValueError: the image would be smaller or larger than the bounds above.
    """
    width, height = image_size(world, width)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle, Wedge

    geo = world.geometry
    b = geo.bounds
    pad = _PAD_M
    span_x, span_y = b.width + 2 * pad, b.height + 2 * pad
    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, span_y / (span_y + _TITLE_M)))
    ax.set_xlim(b.x0 - pad, b.x1 + pad)
    ax.set_ylim(b.y0 - pad, b.y1 + pad)
    ax.set_aspect("equal")
    ax.axis("off")
    font = max(5.0, width / 110.0)
    labels = labels and width / span_x >= MIN_LABEL_PX_PER_M

    rooms = world.layout.rooms
    ax.add_collection(
        PatchCollection(
            [Rectangle((r.rect.x0, r.rect.y0), r.rect.width, r.rect.height) for r in rooms],
            facecolor=_ROOM_FILL,
            edgecolor=_ROOM_FILL,
            zorder=0,
        )
    )
    if labels:
        for room in rooms:
            r = room.rect
            ax.text(
                r.x0 + 0.15,
                r.y1 - 0.15,
                f"{room.id} ({room.room_class})",
                fontsize=font,
                va="top",
                ha="left",
                color="#777777",
                zorder=1,
            )
    line_w = max(1.0, geo.wall_radius * 2 * width / span_x * 72 / dpi)
    ax.add_collection(
        LineCollection(
            [((x0, y0), (x1, y1)) for x0, y0, x1, y1 in geo.walls],
            colors=_WALL,
            linewidths=line_w,
            capstyle="round",
            zorder=3,
        )
    )
    if labels:
        for did, dg in geo.doors.items():
            ax.text(
                *dg.center, did, fontsize=font, ha="center", va="center", color="#2f855a", zorder=4
            )
    objects = world.layout.objects
    ax.add_collection(
        PatchCollection(
            [Polygon(list(o.corners()), closed=True) for o in objects],
            facecolor=_OBJECT,
            edgecolor="#7b5e2b",
            zorder=2,
        )
    )
    if labels:
        for o in objects:
            ax.text(
                o.pose[0],
                o.pose[1],
                o.object_class,
                fontsize=font * 0.85,
                ha="center",
                va="center",
                zorder=4,
            )

    if trajectory and len(world.trajectory) > 1:
        pts = np.asarray(world.trajectory)
        ax.plot(pts[:, 0], pts[:, 1], color=_TRAJECTORY, linewidth=1.5, zorder=5)
    pose = world.pose
    c = world.config
    if cones:
        deg = math.degrees
        for off in c.object_camera_offsets_rad:
            mid, half = pose.theta + off, c.object_camera_fov_rad / 2
            ax.add_patch(
                Wedge(
                    (pose.x, pose.y),
                    c.object_camera_range_m,
                    deg(mid - half),
                    deg(mid + half),
                    color=_OBJECT_CONE,
                    alpha=0.12,
                    zorder=1,
                )
            )
        half = c.door_camera_fov_rad / 2
        ax.add_patch(
            Wedge(
                (pose.x, pose.y),
                c.door_camera_range_m,
                deg(pose.theta - half),
                deg(pose.theta + half),
                fill=False,
                ec=_DOOR_CONE,
                linestyle="--",
                linewidth=0.8,
                zorder=1,
            )
        )
    ax.add_patch(Circle((pose.x, pose.y), c.robot_radius_m, color=_ROBOT, zorder=6))
    ax.plot(
        [pose.x, pose.x + c.robot_radius_m * math.cos(pose.theta)],
        [pose.y, pose.y + c.robot_radius_m * math.sin(pose.theta)],
        color="white",
        linewidth=1.5,
        zorder=7,
    )
    if title is None:
        title = (
            f"{world.layout.name}: robot in {world.current_room()}, target {world.layout.target}"
        )
    fig.text(
        0.5, 1.0 - 0.25 / (span_y + _TITLE_M), title, ha="center", va="center", fontsize=font * 1.2
    )
    canvas.draw()
    image = np.asarray(canvas.buffer_rgba())[..., :3].copy()
    return image


def map_lines(semantic_map: Any) -> list[str]:
    """The semantic map as text lines: places with their belief, doors, connections."""
    lines = []
    objects = {o.id: o.object_class for o in semantic_map.objects}
    for p in semantic_map.places:
        here = "*" if p.id == semantic_map.current_place else " "
        if p.room is None:
            belief = "unknown" if p.visited else "seen through a door"
        else:
            prob = dict(p.posterior).get(p.room, 0.0)
            belief = f"{p.room} (P = {prob:.2f})"
        seen = ", ".join(objects.get(o, o) for o in p.objects)
        lines.append(f"{here}{p.id}: {belief}" + (f"  [{seen}]" if seen else ""))
    for c in semantic_map.connections:
        door = next((d for d in semantic_map.doors if d.id == c.door), None)
        flag = "visited" if door is not None and door.visited else "not visited"
        lines.append(f"  {c.a} -{c.door}- {c.b} ({flag})")
    return lines


def render_episode(world: World, perception: Any = None, width: int = 640) -> np.ndarray:
    """A frame for an environment: :func:`render_world` titled with the situation and,
    when ``perception`` is given, a panel with its semantic map below."""
    title = None
    situation = getattr(perception, "situation", None)
    if situation is not None:
        title = str(situation)
        if len(title) > 110:
            title = title[:107] + "..."
    house = render_world(world, width=width, title=title)
    semantic_map = getattr(perception, "semantic_map", None)
    if semantic_map is None:
        return house
    lines = map_lines(semantic_map)
    if len(lines) > MAX_PANEL_LINES:
        lines = [*lines[: MAX_PANEL_LINES - 1], f"... and {len(lines) - MAX_PANEL_LINES + 1} more"]
    return np.vstack([house, _text_panel(["semantic map", *lines], width)])


def _text_panel(lines: list[str], width: int) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100
    font = max(5.0, width / 110.0)
    line_px = font * 1.6 * dpi / 72
    height = max(32, round(line_px * (len(lines) + 1)))
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    for i, line in enumerate(lines):
        y = 1.0 - (i + 0.8) * line_px / height
        fig.text(0.02, y, line, fontsize=font, family="monospace", va="center")
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def save_png(image: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """Write an ``(H, W, 3)`` ``uint8`` image to ``path`` as PNG, atomically."""
    import matplotlib.image

    buffer = io.BytesIO()
    matplotlib.image.imsave(buffer, image, format="png")
    return atomic_write_bytes(path, buffer.getvalue())


class HumanWindow:
    """A pygame window that shows rgb frames (needs the ``render`` extra)."""

    def __init__(self, title: str = "wrra") -> None:
        try:
            import pygame
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise MissingExtraError(
                "human rendering needs pygame: pip install 'wrra[render]'"
            ) from exc
        self._pg = pygame
        self._title = title
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray, fps: float | None = None) -> None:
        """Show one ``(H, W, 3)`` frame, waiting to keep ``fps`` frames per second."""
        pg = self._pg
        h, w = frame.shape[:2]
        if self._screen is None:
            pg.init()
            pg.display.set_caption(self._title)
            self._screen = pg.display.set_mode((w, h))
            self._clock = pg.time.Clock()
        pg.event.pump()
        surface = pg.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
        self._screen.blit(surface, (0, 0))
        pg.display.flip()
        if fps:
            self._clock.tick(fps)

    def close(self) -> None:
        """Close the window."""
        if self._screen is not None:
            self._pg.display.quit()
            self._screen = None
