"""The tile lists: which 8x8 tiles of the G-buffer hold covered pixels (and which group's), filled by the classification pass."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import vulkan as vk

from vkhatch.errors import DeviceError
from vkhatch.gpu.context import GpuContext
from vkhatch.gpu.memory import Buffer
from vkhatch.gpu.pipelines import (
    BufferRange,
)
from vkhatch.graph.pass_interface import (
    group_list_words,
)
from vkhatch.model.effects import EDGE_CELL, WORKGROUP
from vkhatch.model.scene import MAX_OBJECTS


def tile_list_bytes(width: int, height: int) -> int:
    """What TileLists allocates for a width x height G-buffer, besides the group lists: the
    covered, background and near-edge lists (a VkDispatchIndirectCommand, then a word per
    tile) and two words per edge cell (the object -> group table not counted)."""
    tiles = -(-width // WORKGROUP) * -(-height // WORKGROUP)
    cells = -(-width // EDGE_CELL) * -(-height // EDGE_CELL)
    return 3 * (16 + 4 * tiles) + 8 * cells


TILE_LISTS = "covered, background and near-edge lists, edge flags"


class TileLists:
    """The covered and background tile lists: each a VkDispatchIndirectCommand (x = tile
    count) followed by the tiles, packed x | y << 16. Host-visible, so counts can be read.

    Scenes add `object_groups` (object id -> group, id 0 = background) and `group` (the
    shader's group_tiles): one list per group laid out the same way, group g's at byte
    g * group_stride."""

    USAGE = (
        vk.VK_BUFFER_USAGE_STORAGE_BUFFER_BIT
        | vk.VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT
        | vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT
    )

    def __init__(self, ctx: GpuContext, width: int, height: int) -> None:
        self.ctx = ctx
        self.columns, self.rows = -(-width // WORKGROUP), -(-height // WORKGROUP)
        size = 16 + 4 * self.columns * self.rows
        self.covered = Buffer(ctx, size, self.USAGE, host=True)
        self.background = Buffer(ctx, size, self.USAGE, host=True)
        self.object_groups = Buffer(ctx, 4 * (MAX_OBJECTS + 1), vk.VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, host=True)
        self.object_groups.write(np.full(MAX_OBJECTS + 1, 0xFFFFFFFF, np.uint32))
        self.group_capacity = 0
        self.group = Buffer(ctx, 16, self.USAGE, host=True)  # grown by ensure_groups
        # Per edge cell: boundary flags, then the smallest normal cosine (vkhatch/graph/edges.py).
        self.cell_columns, self.cell_rows = -(-width // EDGE_CELL), -(-height // EDGE_CELL)
        self.cells = self.cell_columns * self.cell_rows
        self.edges = Buffer(ctx, 8 * self.cells, self.USAGE, host=True)
        self.near_edge = Buffer(ctx, size, self.USAGE, host=True)  # the covered tiles near an edge

    @property
    def total(self) -> int:
        return self.columns * self.rows

    @property
    def group_stride(self) -> int:
        """Bytes between two groups' lists in `group`."""
        return 4 * group_list_words(self.total)

    def ensure_groups(self, count: int) -> bool:
        """Room for `count` group lists; True when the buffer was replaced (rebind it)."""
        if count <= self.group_capacity:
            return False
        self.group.close()
        self.group_capacity = max(count, 2 * self.group_capacity)
        self.group = Buffer(self.ctx, self.group_stride * self.group_capacity, self.USAGE, host=True)
        return True

    def set_object_groups(self, groups: Sequence[int]) -> None:
        """Object i (stored as id i + 1) belongs to group groups[i]."""
        table = np.full(MAX_OBJECTS + 1, 0xFFFFFFFF, np.uint32)
        table[1 : 1 + len(groups)] = groups
        self.object_groups.write(table)

    def list_for(self, kind: str, group: int | None = None) -> Buffer | BufferRange:
        if (
            group is not None
        ):  # a scene group's pass: its group's tiles, whatever its kind (no near-edge list per group)
            return BufferRange(self.group, group * self.group_stride, self.group_stride)
        if kind == "near_edge":
            return self.near_edge
        if kind not in ("covered", "background"):  # "all" is a grid, not a list
            raise DeviceError(f"no tile list of kind {kind!r}: the lists are covered, background and near_edge")
        return self.covered if kind == "covered" else self.background

    def buffer(self, name: str) -> Buffer:
        """A buffer the classification pass writes or reads, by its slot name."""
        return {"covered_tiles": self.covered, "background_tiles": self.background, "group_tiles": self.group,
                "object_groups": self.object_groups, "edge_tiles": self.edges,
                "near_edge_tiles": self.near_edge}[name]  # fmt: skip

    def located(self, kind: str, group: int | None) -> tuple[Buffer, int]:
        where = self.list_for(kind, group)
        return (where.buffer, where.offset) if isinstance(where, BufferRange) else (where, 0)

    def count(self, kind: str, group: int | None = None) -> int:
        if kind == "all" and group is None:
            return self.total
        buffer, offset = self.located(kind, group)
        return int(buffer.read(np.uint32, count=1, offset=offset)[0])

    def tiles(self, kind: str, group: int | None = None) -> set[tuple[int, int]]:
        """The tiles of one list as (x, y) (for tests)."""
        buffer, offset = self.located(kind, group)
        packed = buffer.read(np.uint32, count=self.count(kind, group), offset=offset + 16)
        return {(int(p & 0xFFFF), int(p >> 16)) for p in packed}

    def edge_tiles(self) -> tuple[np.ndarray, np.ndarray]:
        """(cell rows, cell columns) boundary flags and smallest normal cosines (NaN: no
        covered pair) of the edge cells, for tests."""
        words = self.edges.read(np.uint32, count=2 * self.cells)
        codes = words[self.cells :]
        bits = np.where(codes & 0x80000000, codes & 0x7FFFFFFF, ~codes).astype(np.uint32)
        least = bits.view(np.float32).astype(np.float64)
        least[codes == 0xFFFFFFFF] = np.nan
        shape = (self.cell_rows, self.cell_columns)
        return words[: self.cells].reshape(shape), least.reshape(shape)

    def close(self) -> None:
        for buffer in (self.covered, self.background, self.object_groups, self.group, self.edges, self.near_edge):
            buffer.close()
