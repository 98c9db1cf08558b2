"""The skeleton as a Tree: root at the top, children nested, End Sites as leaves."""

from __future__ import annotations

from textual.widgets.tree import TreeNode

from ..skeleton import Skeleton
from .names import NameTree


class JointTree(NameTree):
    """Each node's data is its point index (joints, then End Sites, as FK numbers them).
    A name too long for the panel loses its middle; the inspector shows it in full."""

    def __init__(self, skeleton: Skeleton, *, id: str | None = None) -> None:
        super().__init__("skeleton", id=id)
        self.show_root = False
        self.guide_depth = 2
        self.nodes_by_point: dict[int, TreeNode[int]] = {}
        self.set_skeleton(skeleton)

    def set_skeleton(self, skeleton: Skeleton) -> None:
        self.clear()
        self.nodes_by_point = {}
        joint_count = len(skeleton.joints)
        site_names = skeleton.end_site_names
        children: dict[int, list[int]] = {}
        for index, joint in enumerate(skeleton.joints):
            children.setdefault(joint.parent, []).append(index)
        sites: dict[int, list[int]] = {}
        for k, site in enumerate(skeleton.end_sites):
            sites.setdefault(site.parent, []).append(k)

        def add(parent_node: TreeNode[int], joint: int) -> None:
            has_children = bool(children.get(joint) or sites.get(joint))
            node = parent_node.add(skeleton.joints[joint].name, data=joint, expand=True, allow_expand=has_children)
            self.nodes_by_point[joint] = node
            for child in children.get(joint, []):
                add(node, child)
            for k in sites.get(joint, []):
                self.nodes_by_point[joint_count + k] = node.add_leaf(site_names[k], data=joint_count + k)

        for root in children.get(-1, []):
            add(self.root, root)
        self.root.expand()

    def show_point(self, point: int | None) -> None:
        """Move the cursor to a point's node (without re-announcing it as a new selection)."""
        node = self.nodes_by_point.get(point) if point is not None else None
        if node is not None and self.cursor_node is not node:
            self.move_cursor(node)
