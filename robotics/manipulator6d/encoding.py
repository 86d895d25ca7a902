"""A scene encoded once for planning: the CNN's pass over its voxels and, with the planner's
``table_nodes`` > 0, the pull-back's workspace metric tabulated over the arm's reach
(``PullbackField.tabulated``).  The suite and ``plan6d`` build the planner's metric here, so both
count the same work as the scene's encoding, apart from each query's plan."""

from __future__ import annotations

import torch

from robotics.manipulator6d.plan import PlanConfig


def check_table_option(field, plan: PlanConfig) -> None:
    """ValueError where the planner asks for a table (``table_nodes``) of a field that has none to make."""
    if plan.table_nodes and not hasattr(field, "tabulated"):
        raise ValueError("table_nodes needs a field whose metric is a workspace metric's pull-back "
                         "(field.readout=pullback)")


def scene_metric(field, grid: torch.Tensor, plan: PlanConfig):
    """(metric: q (..., 6) → G (..., 6, 6), feature map) of one scene's voxel grid."""
    check_table_option(field, plan)
    with torch.no_grad():
        fmap = field.encode(grid)
        if plan.table_nodes:
            return field.tabulated(fmap, plan.table_nodes, plan.table_spacing, plan.table_log_scale), fmap
    return (lambda x: field(x, fmap)), fmap
