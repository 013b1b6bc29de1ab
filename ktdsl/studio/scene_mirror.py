"""The MuJoCo world mirrored in a viser scene: one node per moving body, its geoms as primitive meshes.

Geometry is read from the compiled model's geoms (boxes, spheres, capsules, cylinders, ellipsoids,
planes); there is no separate asset pipeline. Bodies that never move (the table) are placed once;
the others are posed from ``data.xpos``/``data.xquat`` on each :meth:`SceneMirror.update`. The
particles of a pourable (water, coffee) are one point cloud, which is cheaper than a node per sphere.
"""

from __future__ import annotations

import mujoco
import numpy as np
import trimesh
import viser

PLANE_HALF_SIZE = 1.5
"""m: how far a plane geom (infinite in MuJoCo) is drawn when its size leaves it unbounded."""


def geom_mesh(model: mujoco.MjModel, geom: int) -> trimesh.Trimesh | None:
    """A triangle mesh of one geom in its own frame, or ``None`` for a type the mirror does not draw."""
    kind, size = int(model.geom_type[geom]), model.geom_size[geom]
    types = mujoco.mjtGeom
    if kind == types.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * size)
    if kind == types.mjGEOM_SPHERE:
        return trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    if kind == types.mjGEOM_CAPSULE:
        return trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[16, 16])
    if kind == types.mjGEOM_CYLINDER:
        return trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=24)
    if kind == types.mjGEOM_ELLIPSOID:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale(size)
        return mesh
    if kind == types.mjGEOM_PLANE:
        half = [s if s > 0 else PLANE_HALF_SIZE for s in size[:2]]
        return trimesh.creation.box(extents=(2 * half[0], 2 * half[1], 1e-3))
    if kind == types.mjGEOM_MESH:
        # The Franka profiles' links: MuJoCo's compiled copy, already in the geom's frame.
        mesh = int(model.geom_dataid[geom])
        vertices = model.mesh_vert[model.mesh_vertadr[mesh] : model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
        faces = model.mesh_face[model.mesh_faceadr[mesh] : model.mesh_faceadr[mesh] + model.mesh_facenum[mesh]]
        return trimesh.Trimesh(vertices=vertices.copy(), faces=faces.copy(), process=False)
    return None


def _particle_body(model: mujoco.MjModel, body: int) -> bool:
    # Particles are named `<container>/particle<i>` by the world builder.
    return "/particle" in model.body(body).name


class SceneMirror:
    """Adds the world's geoms to ``server``'s scene under ``/world`` and keeps their poses in step."""

    def __init__(self, server: viser.ViserServer, model: mujoco.MjModel, data: mujoco.MjData):
        self.server, self.model, self.data = server, model, data
        self.nodes: list[viser.SceneNodeHandle] = []
        """Every node added, so a new session's world can replace this one."""
        self.moving: dict[int, viser.FrameHandle] = {}
        """Body id to its scene node, for every body with a degree of freedom above it."""
        particles = [b for b in range(model.nbody) if _particle_body(model, b)]
        self.particles = np.array(particles, dtype=int)
        for body in range(1, model.nbody):
            if body in set(particles):
                continue
            geoms = [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) == body and model.geom_rgba[g][3] > 0]
            name = f"/world/{model.body(body).name or f'body{body}'}"
            frame = server.scene.add_frame(name, show_axes=False, position=data.xpos[body], wxyz=data.xquat[body])
            for geom in geoms:
                mesh = geom_mesh(model, geom)
                if mesh is None:
                    continue
                rgba = model.geom_rgba[geom]
                server.scene.add_mesh_simple(
                    f"{name}/g{geom}",
                    vertices=np.asarray(mesh.vertices, dtype=np.float32),
                    faces=np.asarray(mesh.faces, dtype=np.uint32),
                    color=tuple(int(c * 255) for c in rgba[:3]),
                    opacity=None if rgba[3] >= 1 else float(rgba[3]),
                    position=model.geom_pos[geom],
                    wxyz=model.geom_quat[geom],
                    flat_shading=int(model.geom_type[geom]) == mujoco.mjtGeom.mjGEOM_BOX,
                    cast_shadow=False,
                    receive_shadow=False,
                )
            self.nodes.append(frame)
            if _moves(model, body):
                self.moving[body] = frame
        self.cloud: viser.PointCloudHandle | None = None
        if len(self.particles):
            radius = float(max(model.geom_size[g][0] for g in range(model.ngeom)
                               if int(model.geom_bodyid[g]) in set(particles)))
            colors = np.array([_body_color(model, b) for b in self.particles], dtype=np.uint8)
            self.cloud = server.scene.add_point_cloud(
                "/world/particles", points=data.xpos[self.particles].astype(np.float32), colors=colors,
                point_size=2 * radius, point_shape="circle",
            )
            self.nodes.append(self.cloud)

    def remove(self) -> None:
        """Take this world off the scene."""
        for node in self.nodes:
            node.remove()

    def update(self) -> None:
        """Send every moving body's current pose (call from the thread that steps the simulation)."""
        with self.server.atomic():
            for body, frame in self.moving.items():
                frame.position = self.data.xpos[body]
                frame.wxyz = self.data.xquat[body]
            if self.cloud is not None:
                self.cloud.points = self.data.xpos[self.particles].astype(np.float32)


def _moves(model: mujoco.MjModel, body: int) -> bool:
    """Whether a joint or a mocap sits on ``body`` or one of its ancestors."""
    while body > 0:
        if model.body_jntnum[body] > 0 or model.body_mocapid[body] >= 0:
            return True
        body = int(model.body_parentid[body])
    return False


def _body_color(model: mujoco.MjModel, body: int) -> tuple[int, int, int]:
    geom = int(model.body_geomadr[body])
    return tuple(int(c * 255) for c in model.geom_rgba[geom][:3])
