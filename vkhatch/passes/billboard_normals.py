"""The billboard-normals pass (glsl/billboard_normals.comp): a billboard's primitives
evaluated into its normal map, once per shape (texture generation, not per frame).

Like the classification pass it is dispatched on its own, over a full grid of the drawing's
texels, outside the frame graph: `render_normal_map` uploads the primitives as the pass's
std140 Params, runs it once and reads the rgba16f image back (xyz = unit normal in the
drawing's frame, w = depth above the billboard's plane, units of the drawing's height).
Twin: vkhatch/reference/billboard.py (primitive_normals).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import vulkan as vk

from vkhatch.gpu.commands import download_image, image_barrier, one_shot
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import FORMATS, Buffer, Image
from vkhatch.gpu.pipelines import STORAGE_IMAGE, UNIFORM_BUFFER, Binding, ComputePipeline
from vkhatch.gpu.std140 import pack, uniform
from vkhatch.graph.pass_interface import ComputePass, ImageSlot
from vkhatch.graph.registry import register_pass
from vkhatch.model.billboard import MAX_PRIMITIVES, PRIMITIVE_KINDS

NORMAL_MAP = "billboard_normals"


@dataclass(frozen=True)
class BillboardNormalsParams:
    count: int = uniform("int", 0, doc="primitives in use")
    to_local: np.ndarray = uniform("mat4", count=MAX_PRIMITIVES, doc="drawing frame -> primitive frame")
    extent: np.ndarray = uniform("vec4", count=MAX_PRIMITIVES, doc="xyz: size per kind; w: kind (PRIMITIVE_KINDS)")


@register_pass
class BillboardNormalsPass(ComputePass):
    name = "billboard_normals"
    shader = "billboard_normals"
    images = (ImageSlot(NORMAL_MAP, "rgba16f", "write"),)
    buffers = ()
    Params = BillboardNormalsParams
    tiles = "all"
    twin = "vkhatch.reference.billboard:primitive_normals"
    stage = None  # run on its own, once per billboard shape, not in a frame
    shared_constants = {
        f"KIND_{kind.upper()}": ("int", code, f"billboard primitive kind (extent.w): {kind}")
        for code, kind in enumerate(PRIMITIVE_KINDS)
    }


def normals_params(primitives: Sequence) -> BillboardNormalsParams:
    """The primitives as the pass's uniform block (float32 on the GPU)."""
    to_local = np.zeros((MAX_PRIMITIVES, 16))
    extent = np.zeros((MAX_PRIMITIVES, 4))
    for i, p in enumerate(primitives):
        rotation, centre = p.rotation_matrix, np.asarray(p.position, np.float64)
        matrix = np.eye(4)
        matrix[:3, :3] = rotation.T
        matrix[:3, 3] = -rotation.T @ centre
        to_local[i] = matrix.reshape(16)
        extent[i] = (*p.extent, PRIMITIVE_KINDS.index(p.kind))
    return BillboardNormalsParams(count=len(primitives), to_local=to_local, extent=extent)


def render_normal_map(ctx: GpuContext, primitives: Sequence, width: int, height: int) -> np.ndarray:
    """(height, width, 4) float32: the pass's normal map of the primitives."""
    cls = BillboardNormalsPass
    numbers = cls.bindings()
    fmt = FORMATS["rgba16f"]
    usage = vk.VK_IMAGE_USAGE_STORAGE_BIT | vk.VK_IMAGE_USAGE_TRANSFER_SRC_BIT
    bindings = [Binding(numbers["params"], UNIFORM_BUFFER), Binding(numbers[NORMAL_MAP], STORAGE_IMAGE)]
    params = pack(normals_params(primitives))
    with (
        Image(ctx, width, height, fmt.vk_format, usage) as image,
        Buffer(ctx, params.nbytes, vk.VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, host=True) as block,
        ComputePipeline(ctx, f"{cls.shader}.comp.spv", bindings) as pipeline,
    ):
        block.write(params)
        pipeline.descriptors.write({numbers["params"]: block, numbers[NORMAL_MAP]: image})
        with one_shot(ctx) as cmd:
            image_barrier(
                cmd, image, vk.VK_IMAGE_LAYOUT_UNDEFINED, vk.VK_IMAGE_LAYOUT_GENERAL,
                vk.VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, vk.VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                0, vk.VK_ACCESS_SHADER_WRITE_BIT,
            )  # fmt: skip
            pipeline.dispatch(cmd, width, height)
        return download_image(ctx, image, vk.VK_IMAGE_LAYOUT_GENERAL, fmt.dtype, fmt.channels).astype(np.float32)
