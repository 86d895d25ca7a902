"""A scene encoded once for planning: the CNN's pass over its voxels and, with the planner's
``table_nodes`` > 0, the pull-back's workspace metric tabulated over the arm's reach
(``PullbackField.tabulated``, through ``readout_density`` times as many points a link); with
``workspace_power`` = k ≠ 1 the pull-back of g^k, tabulated or not.
The suite and ``plan6d`` build the planner's metric here, so both count the same work as the scene's
encoding, apart from each query's plan."""

from __future__ import annotations

import torch

from robotics.manipulator6d.plan import PlanConfig

# the PlanConfig keys that ``scene_metric`` reads: configurations that agree on them can share one encoded scene
ENCODING_KEYS = ("table_nodes", "table_spacing", "table_log_scale", "workspace_power", "readout_density",
                 "compiled_form")


def check_encoding_options(field, plan: PlanConfig) -> None:
    """ValueError where the planner asks for a table (``table_nodes``) or a power of the workspace metric
    (``workspace_power``) of a field that has no workspace metric."""
    for key, asked in (("table_nodes", plan.table_nodes), ("workspace_power", plan.workspace_power != 1)):
        if asked and not hasattr(field, "tabulated"):
            raise ValueError(f"{key} needs a field whose metric is a workspace metric's pull-back "
                             "(field.readout=pullback)")


def scene_metric(field, grid: torch.Tensor, plan: PlanConfig):
    """(metric: q (..., 6) → G (..., 6, 6), feature map) of one scene's voxel grid."""
    check_encoding_options(field, plan)
    with torch.no_grad():
        fmap = field.encode(grid)
        if plan.table_nodes:
            return field.tabulated(fmap, plan.table_nodes, plan.table_spacing, plan.table_log_scale,
                                   plan.workspace_power, plan.readout_density, plan.compiled_form), fmap
    if plan.workspace_power != 1:
        return (lambda x: field(x, fmap, plan.workspace_power)), fmap
    return (lambda x: field(x, fmap)), fmap
