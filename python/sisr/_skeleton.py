"""A clip's hierarchy as plain Python objects (copied once from libsisr's sisr_skeleton)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np

from ._errors import text

CHANNEL_NAMES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


@dataclass(frozen=True)
class Joint:
    """One node of the hierarchy: a ROOT, a JOINT or an End Site, in the file's order."""

    name: str                    #: as written after ROOT/JOINT ("" or the text after End Site)
    parent: int                  #: index of the parent node in Skeleton.nodes, -1 for a ROOT
    offset: Tuple[float, float, float]
    channels: Tuple[str, ...]    #: e.g. ("Xposition", ..., "Zrotation"), in the file's order
    first_channel: int           #: column of its first channel in a frame
    is_end_site: bool
    depth: int

    @property
    def rotation_order(self) -> str:
        """The axes of its rotation channels in the file's order, e.g. "ZXY" ("" if none)."""
        return "".join(c[0] for c in self.channels if c.endswith("rotation"))


class Skeleton:
    """The hierarchy of a clip.

    ``nodes`` are all nodes in file order (what ``Clip.world_positions`` is indexed by),
    ``joints`` the ROOT and JOINT nodes alone (``Clip.local_quaternions``), ``channel_names``
    one name per column of ``Clip.channels`` ("Hips.Xposition"), ``text`` the HIERARCHY
    section verbatim.
    """

    def __init__(self, c_skel):
        s = c_skel
        self.nodes: List[Joint] = []
        for i in range(s.nnodes):
            n = s.nodes[i]
            self.nodes.append(Joint(
                name=text(n.name),
                parent=int(n.parent),
                offset=(float(n.offset[0]), float(n.offset[1]), float(n.offset[2])),
                channels=tuple(CHANNEL_NAMES[n.ch[k]] for k in range(n.nch)),
                first_channel=int(n.first_channel),
                is_end_site=bool(n.is_end_site),
                depth=int(n.depth),
            ))
        self.joints: List[Joint] = [n for n in self.nodes if not n.is_end_site]
        self.nchannels: int = int(s.nchannels)
        self.frame_time: float = float(s.frame_time)
        raw = bytes(s.prefix[s.skeleton_off:s.skeleton_off + s.skeleton_len])
        self.text: str = raw.decode("utf-8", "replace")
        self.channel_names: List[str] = []
        for n in self.nodes:
            self.channel_names.extend(f"{n.name}.{c}" for c in n.channels)

    @property
    def names(self) -> List[str]:
        """The joint names (ROOT and JOINT nodes), in file order."""
        return [j.name for j in self.joints]

    @property
    def parents(self) -> np.ndarray:
        """Parent index of every node (-1 for a ROOT), int32."""
        return np.array([n.parent for n in self.nodes], dtype=np.int32)

    @property
    def offsets(self) -> np.ndarray:
        """OFFSET of every node, float64 (nodes x 3)."""
        return np.array([n.offset for n in self.nodes], dtype=np.float64).reshape(-1, 3)

    def __repr__(self) -> str:
        return (f"<sisr.Skeleton {len(self.joints)} joints, "
                f"{len(self.nodes) - len(self.joints)} End Sites, {self.nchannels} channels>")
