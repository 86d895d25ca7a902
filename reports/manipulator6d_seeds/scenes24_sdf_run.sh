#!/bin/bash
# Issue 15: the 24-scene, 19-point row (scenes24_dense_run.sh) with the scene's signed distance as a second
# input channel of the voxel CNN (field.grid_channels=2; robotics.manipulator6d.scene).  Why: the failures
# concentrate in the queries that have no path keeping the training clearance (narrow_queries.md), where a
# free path passes within a few centimetres of a sphere; the occupancy channel says only inside / outside /
# within half a voxel (2.4 cm) of a surface, so a link point's clearance below ~2 voxels is quantised by the
# grid.  The distance channel gives it at every node to float precision within 0.25 of a surface.  The pools
# are the 24-scene row's (a scene's grid does not enter a pool's key).  Values fixed before the run.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set field.grid_channels=2"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_sdf24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
