"""The 2D mark-up model: skeleton definitions, templates, per-frame points and edit history."""

from .history import (Edit, History, array_edit, fill_tracked, move_point, place_new_joint, set_typed_depth,
                      set_visibility, skeleton_edit, toggle_depth_sign, toggle_keyframe)
from .markup import Markup, PointSource, Visibility, empty_markup, markup_from_dict, markup_to_dict, with_skeleton
from .skeleton_definition import JointSpec, SkeletonDefinition, placement_prompt
from .skeleton_edits import (append_joint, insert_joint, remove_joint, rename_joint, reparent_joint, set_length,
                             suggest_joint_name)
from .skeleton_json import parse_skeleton_json, read_skeleton, write_skeleton
from .templates import TEMPLATE_NAMES, load_template, placement_prompts, save_user_template, template_names

__all__ = [
    "Edit", "History", "JointSpec", "Markup", "PointSource", "SkeletonDefinition", "TEMPLATE_NAMES", "Visibility",
    "append_joint", "array_edit", "empty_markup", "fill_tracked", "insert_joint", "load_template", "markup_from_dict",
    "markup_to_dict", "move_point", "parse_skeleton_json", "place_new_joint", "placement_prompt", "placement_prompts",
    "read_skeleton", "remove_joint", "rename_joint", "reparent_joint", "set_length",
    "save_user_template", "set_typed_depth", "set_visibility", "skeleton_edit", "suggest_joint_name", "template_names", "toggle_depth_sign", "toggle_keyframe", "with_skeleton",
    "write_skeleton",
]
