"""Offscreen render pass, framebuffer and graphics pipeline for the G-buffer pass.

Colour attachments are indexed by fragment-shader output location; a location with
no image is VK_ATTACHMENT_UNUSED, so the G-buffer allocates and writes only the
channels that are called for.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from vkhatch.gpu import vk
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import DEPTH_FORMAT, Image
from vkhatch.gpu.pipelines import Binding, DescriptorSet, Pipeline, ShaderModule, specialization_info
from vkhatch.gpu.resource import GpuResource

COLOR_STAGE = vk.VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | vk.VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT
LATE_DEPTH = vk.VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT
CONSUMER_STAGE = vk.VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | vk.VK_PIPELINE_STAGE_TRANSFER_BIT


@dataclass(frozen=True)
class VertexAttribute:
    location: int
    vk_format: int
    offset: int


class RenderTarget(GpuResource):
    """A render pass and framebuffer over colour images (by location) and a depth image.

    Colour images end the pass in GENERAL layout, ready for compute-shader reads (or in
    `final_layout`: SHADER_READ_ONLY_OPTIMAL for a shadow-map layer the passes sample). A
    colour may be an `ImageLayer`, one layer of an array image.
    """

    kind = "render_target"

    def __init__(
        self,
        ctx: GpuContext,
        colors: Sequence[Image | ImageLayer | None],
        depth: Image | ImageLayer,
        final_layout: int = vk.VK_IMAGE_LAYOUT_GENERAL,
        depth_final_layout: int | None = None,
        clear_colors: Sequence[tuple[float, float, float, float]] | None = None,
        clear_depth: float = 1.0,
    ) -> None:
        """`depth_final_layout`: the depth is kept (stored) and ends the pass in that layout (a
        shadow-map layer; the G-buffer's depth channel, GENERAL); `clear_depth`: 0 for a
        reversed-Z pass (the G-buffer's)."""
        self.width, self.height = depth.width, depth.height
        self.colors = list(colors)
        attachments, references, views = [], [], []
        for image in self.colors:
            if image is None:
                references.append(vk.VkAttachmentReference(attachment=vk.VK_ATTACHMENT_UNUSED))
                continue
            references.append(
                vk.VkAttachmentReference(
                    attachment=len(attachments), layout=vk.VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL
                )
            )
            attachments.append(self._attachment(image.vk_format, final_layout, store=True))
            views.append(image.view)
        depth_ref = vk.VkAttachmentReference(
            attachment=len(attachments), layout=vk.VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL
        )
        kept = depth_final_layout is not None  # the depth is what the pass makes (a shadow-map layer)
        depth_layout = depth_final_layout if kept else vk.VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL
        attachments.append(self._attachment(DEPTH_FORMAT, depth_layout, store=kept))
        views.append(depth.view)
        subpass = vk.VkSubpassDescription(
            pipelineBindPoint=vk.VK_PIPELINE_BIND_POINT_GRAPHICS,
            pColorAttachments=references,
            pDepthStencilAttachment=depth_ref,
        )
        write = vk.VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | vk.VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT
        read = vk.VK_ACCESS_SHADER_READ_BIT | vk.VK_ACCESS_TRANSFER_READ_BIT
        dependencies = [
            # Earlier compute reads / copies of the channels finish before they are overwritten ...
            vk.VkSubpassDependency(
                srcSubpass=vk.VK_SUBPASS_EXTERNAL, dstSubpass=0, srcStageMask=CONSUMER_STAGE,
                dstStageMask=COLOR_STAGE, srcAccessMask=read, dstAccessMask=write,
            ),
            # ... and the compute passes and copies that follow see the written channels (and a
            # shadow-map layer's depth, stored by the late fragment tests).
            vk.VkSubpassDependency(
                srcSubpass=0, dstSubpass=vk.VK_SUBPASS_EXTERNAL, srcStageMask=COLOR_STAGE | LATE_DEPTH,
                dstStageMask=CONSUMER_STAGE, srcAccessMask=write, dstAccessMask=read,
            ),
        ]  # fmt: skip
        self.render_pass = vk.vkCreateRenderPass(
            ctx.device,
            vk.VkRenderPassCreateInfo(pAttachments=attachments, pSubpasses=[subpass], pDependencies=dependencies),
            None,
        )
        self.framebuffer = vk.vkCreateFramebuffer(
            ctx.device,
            vk.VkFramebufferCreateInfo(
                renderPass=self.render_pass, pAttachments=views, width=self.width, height=self.height, layers=1
            ),
            None,
        )
        # Each colour is cleared to its clear_colors entry (by location; default 0).
        self.clear_values = [
            vk.VkClearValue(color=vk.VkClearColorValue(float32=list(clear_colors[i] if clear_colors else (0.0,) * 4)))
            for i, image in enumerate(self.colors)
            if image is not None
        ]
        self.clear_values.append(
            vk.VkClearValue(depthStencil=vk.VkClearDepthStencilValue(depth=clear_depth, stencil=0))
        )
        super().__init__(ctx)

    @staticmethod
    def _attachment(vk_format: int, final_layout: int, store: bool):
        return vk.VkAttachmentDescription(
            format=vk_format,
            samples=vk.VK_SAMPLE_COUNT_1_BIT,
            loadOp=vk.VK_ATTACHMENT_LOAD_OP_CLEAR,
            storeOp=vk.VK_ATTACHMENT_STORE_OP_STORE if store else vk.VK_ATTACHMENT_STORE_OP_DONT_CARE,
            stencilLoadOp=vk.VK_ATTACHMENT_LOAD_OP_DONT_CARE,
            stencilStoreOp=vk.VK_ATTACHMENT_STORE_OP_DONT_CARE,
            initialLayout=vk.VK_IMAGE_LAYOUT_UNDEFINED,
            finalLayout=final_layout,
        )

    def begin(self, cmd) -> None:
        vk.vkCmdBeginRenderPass(
            cmd,
            vk.VkRenderPassBeginInfo(
                renderPass=self.render_pass,
                framebuffer=self.framebuffer,
                renderArea=vk.VkRect2D(
                    offset=vk.VkOffset2D(x=0, y=0), extent=vk.VkExtent2D(width=self.width, height=self.height)
                ),
                pClearValues=self.clear_values,
            ),
            vk.VK_SUBPASS_CONTENTS_INLINE,
        )

    def end(self, cmd) -> None:
        vk.vkCmdEndRenderPass(cmd)

    def _release(self, device) -> None:
        vk.vkDestroyFramebuffer(device, self.framebuffer, None)
        vk.vkDestroyRenderPass(device, self.render_pass, None)


class ImageLayer(GpuResource):
    """A view of one layer of an array image (a render target's colour attachment)."""

    kind = "image_view"

    def __init__(self, ctx: GpuContext, image: Image, layer: int) -> None:
        self.image, self.layer = image, layer
        self.width, self.height, self.vk_format = image.width, image.height, image.vk_format
        self.view = vk.vkCreateImageView(
            ctx.device,
            vk.VkImageViewCreateInfo(
                image=image.handle,
                viewType=vk.VK_IMAGE_VIEW_TYPE_2D,
                format=image.vk_format,
                subresourceRange=vk.VkImageSubresourceRange(
                    aspectMask=image.aspect, baseMipLevel=0, levelCount=1, baseArrayLayer=layer, layerCount=1
                ),
            ),
            None,
        )
        super().__init__(ctx)

    def _release(self, device) -> None:
        vk.vkDestroyImageView(device, self.view, None)


class GraphicsPipeline(Pipeline):
    """Triangle-list pipeline with depth test. `cull_back` culls clockwise triangles: for
    closed meshes wound outward (counter-clockwise seen from outside); open meshes come with
    either winding and are drawn from both sides."""

    def __init__(
        self,
        ctx: GpuContext,
        target: RenderTarget,
        vertex_shader: str,
        fragment_shader: str | None,
        vertex_stride: int,
        attributes: Sequence[VertexAttribute],
        bindings: Sequence[Binding],
        cull_back: bool = False,
        fragment_constants: Mapping[int, bool | int | float] | None = None,
        depth_compare: int = vk.VK_COMPARE_OP_LESS,
    ) -> None:
        """`fragment_constants`: the fragment shader's specialization constants by constant_id;
        `depth_compare`: GREATER for a reversed-Z pass (the G-buffer's)."""
        self.cull_mode = vk.VK_CULL_MODE_BACK_BIT if cull_back else vk.VK_CULL_MODE_NONE
        self.descriptors = DescriptorSet(ctx, bindings, vk.VK_SHADER_STAGE_VERTEX_BIT | vk.VK_SHADER_STAGE_FRAGMENT_BIT)
        self.layout = vk.vkCreatePipelineLayout(
            ctx.device, vk.VkPipelineLayoutCreateInfo(pSetLayouts=[self.descriptors.layout]), None
        )
        spec = specialization_info(fragment_constants or {})
        fragment = ShaderModule(ctx, fragment_shader) if fragment_shader is not None else contextlib.nullcontext()
        with ShaderModule(ctx, vertex_shader) as vert, fragment as frag:
            stages = [
                vk.VkPipelineShaderStageCreateInfo(
                    stage=vk.VK_SHADER_STAGE_VERTEX_BIT, module=vert.handle, pName="main"
                ),
            ]
            if frag is not None:  # none: depth only (a shadow-map layer of a mesh)
                stages.append(vk.VkPipelineShaderStageCreateInfo(
                    stage=vk.VK_SHADER_STAGE_FRAGMENT_BIT, module=frag.handle, pName="main",
                    pSpecializationInfo=spec[0] if spec else None,
                ))  # fmt: skip
            vertex_input = vk.VkPipelineVertexInputStateCreateInfo(
                pVertexBindingDescriptions=[
                    vk.VkVertexInputBindingDescription(
                        binding=0, stride=vertex_stride, inputRate=vk.VK_VERTEX_INPUT_RATE_VERTEX
                    )
                ],
                pVertexAttributeDescriptions=[
                    vk.VkVertexInputAttributeDescription(
                        location=a.location, binding=0, format=a.vk_format, offset=a.offset
                    )
                    for a in attributes
                ],
            )
            viewport = vk.VkViewport(x=0, y=0, width=target.width, height=target.height, minDepth=0.0, maxDepth=1.0)
            scissor = vk.VkRect2D(
                offset=vk.VkOffset2D(x=0, y=0), extent=vk.VkExtent2D(width=target.width, height=target.height)
            )
            all_channels = (
                vk.VK_COLOR_COMPONENT_R_BIT | vk.VK_COLOR_COMPONENT_G_BIT
                | vk.VK_COLOR_COMPONENT_B_BIT | vk.VK_COLOR_COMPONENT_A_BIT
            )  # fmt: skip
            blend = vk.VkPipelineColorBlendStateCreateInfo(
                pAttachments=[
                    vk.VkPipelineColorBlendAttachmentState(blendEnable=vk.VK_FALSE, colorWriteMask=all_channels)
                    for _ in target.colors
                ]
            )
            info = vk.VkGraphicsPipelineCreateInfo(
                pStages=stages,
                pVertexInputState=vertex_input,
                pInputAssemblyState=vk.VkPipelineInputAssemblyStateCreateInfo(
                    topology=vk.VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST
                ),
                pViewportState=vk.VkPipelineViewportStateCreateInfo(pViewports=[viewport], pScissors=[scissor]),
                pRasterizationState=vk.VkPipelineRasterizationStateCreateInfo(
                    polygonMode=vk.VK_POLYGON_MODE_FILL,
                    cullMode=self.cull_mode,
                    # The projection flips y, so a triangle counter-clockwise seen from the
                    # camera is counter-clockwise in framebuffer coordinates too.
                    frontFace=vk.VK_FRONT_FACE_COUNTER_CLOCKWISE,
                    lineWidth=1.0,
                ),
                pMultisampleState=vk.VkPipelineMultisampleStateCreateInfo(
                    rasterizationSamples=vk.VK_SAMPLE_COUNT_1_BIT
                ),
                pDepthStencilState=vk.VkPipelineDepthStencilStateCreateInfo(
                    depthTestEnable=vk.VK_TRUE,
                    depthWriteEnable=vk.VK_TRUE,
                    depthCompareOp=depth_compare,
                ),
                pColorBlendState=blend,
                layout=self.layout,
                renderPass=target.render_pass,
                subpass=0,
            )
            self.handle = vk.vkCreateGraphicsPipelines(ctx.device, ctx.pipeline_cache.handle, 1, [info], None)[0]
        super().__init__(ctx)
