"""The scene planner: from a Scene to what one frame runs.

Objects are grouped by what their pixels need from the compute passes: the style and the
material's specular terms (the colour is rasterized into the G-buffer, so objects that
differ only in colour share a group), and for brush styles the mesh's own texture. Each group gets its own instances of its style's
passes (`vkhatch.plan.frame.plan_frame`), dispatched over the tiles holding that group's pixels
only; the channels are the union of what the groups read, plus `object_id` when there is
more than one group. Objects entirely outside the view frustum are left out of the raster
pass and of the grouping (an effect no visible object uses is not planned).

`plan_scene` makes no Vulkan object: `vkhatch plan` prints `explain_scene`'s rows.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from vkhatch.errors import InputError
from vkhatch.gpu.memory import FORMATS
from vkhatch.graph.gbuffer import CHANNELS, ordered_channels
from vkhatch.graph.pass_interface import (
    FIRST,
    LAST,
    MAX_GROUPS,
    OBJECT_ID,
    OUTPUT,
    PER_GROUP,
    SPECULAR,
    FrameRequest,
    group_list_words,
)
from vkhatch.graph.registry import frame_passes, pass_class
from vkhatch.graph.tiles import TILE_LISTS, tile_list_bytes
from vkhatch.model.camera import Camera, fit_camera
from vkhatch.model.effects import WORKGROUP
from vkhatch.model.light import Material
from vkhatch.model.quality import QUALITIES
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.model.style import HatchingStyle
from vkhatch.passes.resolve import check_supersample
from vkhatch.plan.frame import Plan, PlanRow, channel_rows, plan_frame
from vkhatch.plan.shadows import shadow_rows


@dataclass(frozen=True, eq=False)
class ObjectGroup:
    """Objects drawn by one set of pass instances."""

    index: int
    style: HatchingStyle  # with the scene's paper, when it has one
    material: Material  # the group's specular terms (its objects' colours may differ)
    objects: tuple[int, ...]  # indices into scene.objects
    plan: Plan  # the style's passes and the channels they read


@dataclass(frozen=True, eq=False)
class ScenePlan:
    scene: Scene
    size: tuple[int, int]
    camera: Camera  # the scene's, or the one that frames every object
    groups: tuple[ObjectGroup, ...]
    drawn: tuple[int, ...]  # indices of the objects the raster pass draws
    left_out: tuple[tuple[str, str], ...]  # (object name, why)
    channels: tuple[str, ...]
    paper: tuple[float, float, float]
    supersample: int = 1  # the frame runs at this many times `size` per side, then is resolved
    once: tuple[str, ...] = ()  # the passes run once per frame (ComputePass.runs FIRST or LAST), in order

    @property
    def empty_reason(self) -> str | None:
        """Why the picture will be the bare page, when the plan alone explains it (for the
        CLI's warning, as `vkhatch.model.camera.empty_picture_reason` for one mesh); else None."""
        if not self.drawn:
            count = len(self.scene.objects)
            return (
                "the scene's only object is outside the camera's view"
                if count == 1
                else (f"all {count} objects of the scene are outside the camera's view")
            )
        return None

    @property
    def grouped(self) -> bool:
        """Several groups: passes are restricted to their group's pixels by the object ids."""
        return len(self.groups) > 1

    @functools.cached_property
    def _groups_by_object(self) -> dict[int, int]:
        return {i: group.index for group in self.groups for i in group.objects}

    def group_of(self, object_index: int) -> int | None:
        """The group that draws an object (None: it is not drawn)."""
        return self._groups_by_object.get(object_index)

    @property
    def passes(self) -> tuple[tuple[str, int], ...]:
        """(pass name, group index) of every pass: those run once per frame as group 0."""
        rows = [(name, 0) for name in self.once if pass_class(name).runs == FIRST]
        for group in self.groups:
            rows += [(name, group.index) for name in group.plan.passes if pass_class(name).runs == PER_GROUP]
        return tuple(rows + [(name, 0) for name in self.once if pass_class(name).runs == LAST])

    @property
    def variants(self) -> dict[str, bool]:
        """What the frame's shader code is specialized for (the union over the groups)."""
        return {
            "highlights": any(g.material.specular > 0 for g in self.groups),  # the SPECULAR constant
            "base_color": "base_color" in self.channels,
            "lookup_textures": any(g.style.hatching.scheme == "lookup" and g.style.draws_hatching for g in self.groups),
            "object_ids": OBJECT_ID in self.channels,
            "object_borders": OBJECT_ID in self.channels and any(_draws_borders(g.plan) for g in self.groups),
        }


def _draws_borders(plan: Plan) -> bool:
    """Whether a pass of the plan draws borders between objects from their ids (outlines)."""
    return any(pass_class(name).borders_from_object_ids for name in plan.passes)


def group_key(obj: SceneObject) -> tuple:
    """What decides an object's group: its style and the material terms its passes read, and
    for a brush style the mesh's own texture (the brush pass samples one per group)."""
    texture = id(obj.mesh.texture) if obj.style.brush is not None and obj.mesh.texture is not None else None
    return (obj.style, obj.material.specular, obj.material.shininess, texture)


def fit_scene_camera(scene: Scene, aspect: float) -> Camera:
    """The default camera (as `fit_camera` for one mesh) framing every vertex of every object."""
    return fit_camera(scene_framing(scene), aspect)


def scene_framing(scene: Scene) -> Framing:
    """Every vertex of every object in world space, the scene's box centre and half its
    diagonal: what `fit_camera` and a turntable's orbit read of a mesh."""
    points = np.concatenate([world_positions(o) for o in scene.objects])
    bounds = scene.bounds
    return Framing(world_positions=points, center=bounds.mean(axis=0),
                   radius=float(np.linalg.norm(bounds[1] - bounds[0]) / 2))  # fmt: skip


def scene_quality(scene: Scene) -> str | None:
    """The most accurate quality preset any object's style names (None: none names one): a
    frame is supersampled once for all its objects, so a renderer for the scene takes this
    one's supersampling."""
    names = [o.style.quality for o in scene.objects if o.style.quality is not None]
    return max(names, key=list(QUALITIES).index) if names else None


@dataclass(frozen=True)
class Framing:
    """What fit_camera reads of a mesh."""

    world_positions: np.ndarray
    center: np.ndarray
    radius: float


def world_positions(obj: SceneObject) -> np.ndarray:
    """The object's vertex positions in world space, float64."""
    return obj.mesh.world_positions @ obj.transform[:3, :3].T + obj.transform[:3, 3]


def outside_view(obj: SceneObject, camera: Camera, aspect: float) -> bool:
    """True when the object's world box lies entirely beyond one plane of the view frustum."""
    lo, hi = obj.mesh.bounds
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    mvp = camera.projection_matrix(aspect) @ camera.view_matrix() @ obj.transform
    clip = corners @ mvp.T
    x, y, z, w = clip.T
    return any(plane.all() for plane in (x > w, x < -w, y > w, y < -w, z < 0, z > w))


def plan_scene(
    scene: Scene,
    size: tuple[int, int],
    extra_channels: Iterable[str] = (),
    effects: Iterable[str] = (),
    fuse_lighting: bool | None = None,
    supersample: int = 1,
    fitted_camera: Camera | None = None,
) -> ScenePlan:
    """Decide a frame of `scene` at `size` (width, height: the picture's) without touching a
    device; `supersample` (1, 2 or 4 per side): every pass at that many times the size, and
    one resolve pass for the whole frame. `fitted_camera`: what `fit_scene_camera` gives
    this scene's geometry at this aspect, when the caller has it (a renderer restyling a
    scene without a camera keeps it), so it is not fitted over every vertex again."""
    if not isinstance(scene, Scene):
        raise InputError(f"scene must be a vkhatch.Scene, got {type(scene).__name__}")
    width, height = (int(v) for v in size)
    if width <= 0 or height <= 0:
        raise InputError(f"image size must be positive, got {width}x{height}")
    supersample = check_supersample(supersample)
    aspect = width / height
    camera = scene.camera
    if camera is None:
        camera = fitted_camera if fitted_camera is not None else fit_scene_camera(scene, aspect)
    drawn, left_out = [], []
    for i, obj in enumerate(scene.objects):
        if outside_view(obj, camera, aspect):
            left_out.append((obj.name, "entirely outside the camera's view"))
        else:
            drawn.append(i)
    keys: dict[tuple, list[int]] = {}
    for i in drawn:
        keys.setdefault(group_key(scene.objects[i]), []).append(i)
    if len(keys) > MAX_GROUPS:
        raise InputError(
            f"a scene frame draws at most {MAX_GROUPS} distinct styles and materials, this one has {len(keys)}"
        )
    paper = scene.paper if scene.paper is not None else scene.objects[(drawn or [0])[0]].style.colours.paper
    groups = []
    for index, ((style, specular, shininess, _), members) in enumerate(keys.items()):
        if scene.paper is not None:
            style = dataclasses.replace(style, paper=scene.paper)
        plan = plan_frame(style, extra_channels, effects, fuse_lighting, supersample)
        material = Material(specular=specular, shininess=shininess)
        groups.append(ObjectGroup(index, style, material, tuple(members), plan))
    wanted = set(ordered_channels(extra_channels))
    for group in groups:
        wanted |= set(group.plan.channels)
    frame = groups[0].plan if groups else plan_frame(scene.objects[0].style, extra_channels, effects, fuse_lighting,
                                                     supersample)  # fmt: skip
    if not groups:
        wanted |= set(frame.channels)
    if len(groups) > 1 or (len(drawn) > 1 and any(_draws_borders(g.plan) for g in groups)):
        wanted.add(OBJECT_ID)  # groups' passes tell their pixels apart; outlines draw object borders
    once = tuple(name for name in frame.passes if pass_class(name).runs != PER_GROUP)
    return ScenePlan(
        scene=scene, size=(width, height), camera=camera, groups=tuple(groups), drawn=tuple(drawn),
        left_out=tuple(left_out), channels=ordered_channels(wanted), paper=tuple(paper), supersample=supersample,
        once=once,
    )  # fmt: skip


def explain_scene(plan: ScenePlan) -> list[PlanRow]:
    """The plan as rows (like `vkhatch.plan.frame.explain`): passes per group, allocations with
    their bytes, the variants, and what was left out and why."""
    if not isinstance(plan, ScenePlan):
        raise InputError(f"plan must be a vkhatch.ScenePlan (from plan_scene), got {type(plan).__name__} {plan!r}")
    factor = plan.supersample
    width, height = plan.size[0] * factor, plan.size[1] * factor  # every image at the render size
    pixels = width * height
    scene = plan.scene
    request = FrameRequest(supersample=factor)
    first = [name for name in plan.once if pass_class(name).runs == FIRST]
    rows = [PlanRow("pass", name, pass_class(name).once_summary(request)) for name in first]
    for group in plan.groups:
        names = ", ".join(scene.objects[i].name for i in group.objects)
        where = f"the tiles of group {group.index} ({names})" if plan.grouped else f"the covered tiles ({names})"
        for name in group.plan.passes:
            cls = pass_class(name)
            if cls.runs != PER_GROUP:
                continue
            options = group.plan.options(name)
            uses_ids = plan.grouped or (cls.borders_from_object_ids and OBJECT_ID in plan.channels)
            reads = (*cls.reads_for(group.style, **options), *((OBJECT_ID,) if uses_ids else ()))
            variant = cls.variant_label(group.style, options)
            if SPECULAR in cls.constants:
                variant.append(f"specular={'on' if group.material.specular > 0 else 'off'}")
            label = f"{name}:{group.index}" if plan.grouped else name
            near = " near an edge" if cls.tiles == "near_edge" and not plan.grouped else ""  # groups: all theirs
            rows.append(PlanRow("pass", label, f"over {where}{near}; reads {', '.join(reads)}; {', '.join(variant)}"))
    last = [name for name in plan.once if pass_class(name).runs == LAST]
    rows += [PlanRow("pass", name, pass_class(name).once_summary(request)) for name in last]
    rows += channel_rows(plan.channels, pixels)
    planned = [pass_class(name) for name, _ in plan.passes]
    read = {
        r
        for g in plan.groups
        for name in g.plan.passes
        for r in pass_class(name).reads_for(g.style, **g.plan.options(name))
    }
    transients = {s.name: s.format for cls in planned for s in cls.images
                  if s.access == "write" and s.name in read and s.name not in CHANNELS and s.name != OUTPUT}  # fmt: skip
    for name, fmt in transients.items():  # e.g. the light image of a lighting pass of its own
        rows.append(PlanRow("image", name, f"{fmt}, written by the frame", pixels * FORMATS[fmt].texel_bytes))
    rows.append(PlanRow("image", OUTPUT, "rgba8, written by the frame", pixels * 4))
    for cls in planned:  # what a result pass writes is read back (the resolved picture)
        for slot in cls.images if cls.result else ():
            if slot.access != "read":
                rows.append(PlanRow("image", slot.name, f"{slot.format}, written by the {cls.name} pass",
                                    pixels * FORMATS[slot.format].texel_bytes))  # fmt: skip
    tiles = -(-width // WORKGROUP) * -(-height // WORKGROUP)
    rows.append(PlanRow("image", "tile lists", f"{TILE_LISTS}, {tiles} tiles each", tile_list_bytes(width, height)))
    if plan.grouped:
        size = 4 * group_list_words(tiles) * len(plan.groups)
        rows.append(PlanRow("image", "group tile lists", f"{len(plan.groups)} groups, {tiles} tiles each", size))
    rows.append(PlanRow("image", "readback", "rgba8, host-visible", pixels * 4))
    rows += shadow_rows(scene.lights, scene_quality(scene))
    for name, on in plan.variants.items():
        rows.append(PlanRow("variant", name, "on" if on else "off"))
    for name, why in plan.left_out:
        rows.append(PlanRow("left out", f"object {name}", why))
    if OBJECT_ID not in plan.channels:
        why = "one object" if len(plan.drawn) <= 1 else "one group and no outlines"
        rows.append(PlanRow("left out", "object_id", f"{why}: every pass draws every covered pixel"))
    if "base_color" not in plan.channels:
        rows.append(PlanRow("left out", "base_color", "no group's style draws on the base colour"))
    planned_names = {name for name, _ in plan.passes}
    for cls in frame_passes():  # the passes a style key turns on, which no group's style does
        if cls.style_key is not None and cls.name not in planned_names:
            rows.append(PlanRow("left out", cls.name, "no visible object's style calls for it"))
    if not plan.variants["highlights"]:
        rows.append(PlanRow("left out", "highlights", "no material has specular: SPECULAR = false in every lit pass"))
    return rows


def plan_bytes(plan: ScenePlan) -> int:
    """What the frame allocates, in bytes (the rows' sum)."""
    return sum(row.bytes for row in explain_scene(plan))
