"""Shadow maps a frame needs, planned without a device: which lights cast, their tiles, and
each tile's light frustum (vkhatch/model/shadows.py says what a tile holds).

A directional light's tile is an orthographic render along the light, fitted to the
*receivers* (the world boxes of the objects the camera draws, clipped to the box around the
camera's view frustum) and, toward the light, to every object whose box can cast into that
region (objects far outside the view included). A point light's six faces are 90-degree
perspective renders from it reaching the farthest corner of the scene. The fitted frustum
depends only on the lights, the objects' boxes and the camera's frustum: the renderer
re-renders a tile only where its frustum or the casters' geometry changed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vkhatch.errors import InputError
from vkhatch.model.camera import Camera
from vkhatch.model.light import Light
from vkhatch.model.quality import quality_preset
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.model.shadows import MAX_SHADOW_TILES, POINT_FACES, POINT_NEAR, tiles_of
from vkhatch.plan.frame import PlanRow

# The cube's faces: (axis the face looks along, its up), world space.
CUBE_FACES = (
    ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((0.0, 1.0, 0.0), (0.0, 0.0, -1.0)),
    ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
)


@dataclass(frozen=True, eq=False)
class ShadowTile:
    """One layer of the shadow map: the light it belongs to, world -> light view (the light
    looks along -z; depth d = -z), and how light-view points map to the tile."""

    light: int  # index into the scene's lights
    layer: int
    view: np.ndarray  # (4, 4) float64, world -> light view
    projection: np.ndarray  # (4, 4) float64, light view -> Vulkan clip (x, y in [-1, 1], z in [0, 1])
    scale: tuple[float, float]  # light-view x, y (over d, for a perspective face) -> [-1, 1]
    far: float  # d at depth 1
    perspective: bool
    empty: bool = False  # no receiver in view: the tile holds nothing

    @property
    def key(self) -> bytes:
        """What the rendered tile depends on besides the casters' geometry."""
        return self.view.tobytes() + self.projection.tobytes()


SHADOW_FORMAT = "D32"  # the layers are depth attachments, sampled by the lighting


def shadow_map_bytes(size: int, layers: int) -> int:
    """What the maps allocate: a float32 depth per texel of every layer."""
    return size * size * 4 * layers


def casting_lights(lights) -> tuple[int, ...]:
    """Indices of the lights that cast shadows."""
    return tuple(i for i, light in enumerate(lights) if light.shadows)


def tile_count(lights) -> int:
    """Shadow-map tiles the lights need; more than MAX_SHADOW_TILES is one line."""
    count = sum(tiles_of(light) for light in lights)
    if count > MAX_SHADOW_TILES:
        raise InputError(
            f"at most {MAX_SHADOW_TILES} shadow-map tiles (a directional light casting takes 1, a point light "
            f"{POINT_FACES}), these lights need {count}"
        )
    return count


def _box_corners(box: np.ndarray) -> np.ndarray:
    lo, hi = box
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def object_box(obj: SceneObject) -> np.ndarray:
    """(2, 3) world box of an object; a billboard turns for the camera about its position, so
    its box is the cube around every way it can face."""
    box = obj.world_bounds
    if obj.billboard is None:
        return box
    center, radius = box.mean(axis=0), float(np.linalg.norm(box[1] - box[0])) / 2
    return np.array([center - radius, center + radius])


def view_box(camera: Camera, aspect: float) -> np.ndarray:
    """(2, 3) world box around the camera's view frustum, near to far."""
    tan_y = math.tan(math.radians(camera.fov_y_deg) / 2)
    inverse = np.linalg.inv(camera.view_matrix())
    points = []
    for d in (camera.near, camera.far):
        for sx in (-1, 1):
            for sy in (-1, 1):
                points.append(inverse @ np.array([sx * tan_y * aspect * d, sy * tan_y * d, -d, 1.0]))
    points = np.array(points)[:, :3]
    return np.array([points.min(axis=0), points.max(axis=0)])


def _look(forward: np.ndarray, up_hint: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """World -> view of a viewer at `eye` looking along `forward` (view -z)."""
    if abs(float(np.dot(forward, up_hint))) > 0.99:
        up_hint = np.array([1.0, 0.0, 0.0]) if abs(forward[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up_hint)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, up, -forward
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def _directional_tile(index: int, layer: int, light: Light, scene: Scene, drawn, camera: Camera,
                      aspect: float) -> ShadowTile:  # fmt: skip
    toward = np.asarray(light.direction, dtype=np.float64)
    boxes = [object_box(o) for o in scene.objects]
    receivers = [boxes[i] for i in drawn]
    empty = not receivers
    if empty:
        receivers = boxes
    box = np.array([np.min([b[0] for b in receivers], axis=0), np.max([b[1] for b in receivers], axis=0)])
    frustum = view_box(camera, aspect)
    clipped = np.array([np.maximum(box[0], frustum[0]), np.minimum(box[1], frustum[1])])
    if np.all(clipped[1] >= clipped[0]):
        box = clipped
    rotation = _look(-toward, np.array([0.0, 1.0, 0.0]), np.zeros(3))[:3, :3]
    corners = _box_corners(box) @ rotation.T
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    near_z, far_z = hi[2], lo[2]
    for b in boxes:  # casters: any box over the receivers' rectangle, toward the light of their far end
        c = _box_corners(b) @ rotation.T
        cl, ch = c.min(axis=0), c.max(axis=0)
        if ch[0] >= lo[0] and cl[0] <= hi[0] and ch[1] >= lo[1] and cl[1] <= hi[1] and ch[2] >= far_z:
            near_z = max(near_z, ch[2])
    depth = near_z - far_z
    extent = max(hi[0] - lo[0], hi[1] - lo[1], depth, 1e-300)
    margin = 0.01 * extent
    half = np.maximum((hi[:2] - lo[:2]) / 2, 1e-3 * extent) + margin
    centre = (hi[:2] + lo[:2]) / 2
    near_z += margin
    far = depth + 2 * margin
    view = np.eye(4)
    view[:3, :3] = rotation
    view[:3, 3] = -np.array([centre[0], centre[1], near_z])
    projection = np.array([
        [1 / half[0], 0, 0, 0],
        [0, 1 / half[1], 0, 0],
        [0, 0, -1 / far, 0],
        [0, 0, 0, 1],
    ])  # fmt: skip
    return ShadowTile(index, layer, view, projection, (1 / half[0], 1 / half[1]), far, False, empty)


def _point_tiles(index: int, first_layer: int, light: Light, scene: Scene, empty: bool) -> list[ShadowTile]:
    eye = np.asarray(light.position, dtype=np.float64)
    corners = np.concatenate([_box_corners(object_box(o)) for o in scene.objects])
    far = max(float(np.max(np.linalg.norm(corners - eye, axis=1))) * 1.01, 1e-300)
    near = far * POINT_NEAR
    projection = np.array([
        [1, 0, 0, 0],
        [0, 1, 0, 0],
        [0, 0, far / (near - far), near * far / (near - far)],
        [0, 0, -1, 0],
    ])  # fmt: skip
    tiles = []
    for k, (forward, up) in enumerate(CUBE_FACES):
        view = _look(np.array(forward), np.array(up), eye)
        tiles.append(ShadowTile(index, first_layer + k, view, projection, (1.0, 1.0), far, True, empty))
    return tiles


def plan_shadow_tiles(scene: Scene, drawn, camera: Camera, aspect: float) -> tuple[ShadowTile, ...]:
    """Every shadow-map tile of a frame of `scene` (drawn: the indices of the objects in view)."""
    lights = scene.lights
    tile_count(lights)
    tiles: list[ShadowTile] = []
    for index in casting_lights(lights):
        light = lights[index]
        if light.is_point:
            tiles += _point_tiles(index, len(tiles), light, scene, not drawn)
        else:
            tiles.append(_directional_tile(index, len(tiles), light, scene, drawn, camera, aspect))
    return tuple(tiles)


def shadow_rows(lights, quality: str | None = None) -> list[PlanRow]:
    """The plan's rows for the shadow maps of a frame under `lights` at a quality preset (None:
    the default): the maps with their bytes, or why there are none."""
    casting = casting_lights(lights)
    if not casting:
        return [PlanRow("left out", "shadow maps", "no light casts shadows (shadows = true, --shadows)")]
    layers = tile_count(lights)
    preset = quality_preset(quality or "default")
    size, kernel = preset.shadow_map, 2 * preset.shadow_kernel + 1
    detail = (f"{SHADOW_FORMAT}, {layers} layer{'s' if layers != 1 else ''} of {size}x{size} for "
              f"{len(casting)} light{'s' if len(casting) != 1 else ''}; PCF {kernel}x{kernel}; "
              "rendered from the lights only when a layer is stale")  # fmt: skip
    return [PlanRow("image", "shadow maps", detail, shadow_map_bytes(size, layers))]
