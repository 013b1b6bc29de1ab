"""Headless pictures of a world: offscreen renders from a named scene camera, and where world points fall in them."""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.media.files import write_png
from ktdsl.robot.sim.world import World

DEFAULT_CAMERA = "overview"


class OffscreenCamera:
    """One scene camera with its own offscreen renderer, kept open for as many frames as are taken.

    Opening a renderer makes a GL context, so a video reuses one camera for the whole run.
    ``antialias=False`` drops multisampling, which on a software GL (Mesa llvmpipe) costs about
    half the frame time; stills keep it, video frames at 480x360 go without.
    """

    def __init__(self, world: World, width: int = 640, height: int = 480, camera: str = DEFAULT_CAMERA,
                 antialias: bool = True) -> None:
        model = world.model
        self.camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if self.camera_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise RobotError(f"no camera {camera!r} in {world.scene_path}; cameras: {', '.join(names) or 'none'}")
        if width <= 0 or height <= 0:
            raise RobotError(f"image size must be positive, got {width}x{height}")
        self.world = world
        self.camera = camera
        self.width, self.height = width, height
        # The offscreen buffer must hold the image; shadows cost most of the frame time on Mesa.
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        model.vis.quality.shadowsize = 0
        # The sample count is read when the GL context is made; the model keeps its own for other cameras.
        samples = model.vis.quality.offsamples
        if not antialias:
            model.vis.quality.offsamples = 0
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as error:  # noqa: BLE001 - each GL backend fails in its own way (FatalError, GLFW, ctypes)
            backend = os.environ.get("MUJOCO_GL", "")
            raise RobotError(
                f"cannot render offscreen with MUJOCO_GL={backend!r} ({type(error).__name__}: {error}); without a "
                "display, use MUJOCO_GL=egl (libegl1) or MUJOCO_GL=osmesa (libosmesa6)"
            ) from None
        finally:
            model.vis.quality.offsamples = samples

    def capture(self) -> np.ndarray:
        """An RGB image, shape (height, width, 3) uint8, of the world's current state."""
        self._renderer.update_scene(self.world.data, camera=self.camera)
        return self._renderer.render().copy()

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (column, row), shape (n, 2), of world points, shape (n, 3), in this camera's image.

        MuJoCo cameras look along their -z axis with x to the right and y up; ``fovy`` is vertical.
        """
        data, model = self.world.data, self.world.model
        position = data.cam_xpos[self.camera_id]
        rotation = data.cam_xmat[self.camera_id].reshape(3, 3)
        local = (np.asarray(points, dtype=float).reshape(-1, 3) - position) @ rotation
        focal = 0.5 * self.height / np.tan(np.radians(model.cam_fovy[self.camera_id]) / 2)
        depth = -local[:, 2]
        column = 0.5 * self.width + focal * local[:, 0] / depth
        row = 0.5 * self.height - focal * local[:, 1] / depth
        return np.stack([column, row], axis=1)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> OffscreenCamera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def render(world: World, width: int = 640, height: int = 480, camera: str = DEFAULT_CAMERA) -> np.ndarray:
    """An RGB image, shape (height, width, 3) uint8, of the world's current state from ``camera``."""
    with OffscreenCamera(world, width, height, camera) as lens:
        return lens.capture()


def render_png(
    world: World, path: str | Path, width: int = 640, height: int = 480, camera: str = DEFAULT_CAMERA
) -> None:
    """Render the world from ``camera`` and write the picture to ``path`` (atomically)."""
    write_png(render(world, width, height, camera), path)
