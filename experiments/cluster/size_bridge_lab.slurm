#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# A Slurm job running the size-bridged calibration with the lab's cylinder itself
# (experiments/lifting_cylinder/calibrate_size_bridge.toml with verify_at_lab_size = true): the fit
# at 30 mm, the fitted value at 45, 60 and 100 mm, and the measured 100 mm angle beside the
# extrapolated one. `demcal calibrate` under srun/mpirun runs the search on every rank in lockstep,
# seed k of each candidate (and of each size-bridge run) on rank k % ntasks, each seed with
# threads_per_run OpenMP threads; rank 0 writes the outputs (the same as one process would).
# Submit from the repository root:
#   sbatch experiments/cluster/size_bridge_lab.slurm [OUT_DIR]
# Resubmitting continues from the logs in OUT_DIR (--resume is added when they exist).
#SBATCH --job-name=demcal-size-bridge
#SBATCH --nodes=1
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=8
#SBATCH --time=24:00:00
#SBATCH --output=demcal-size-bridge-%j.out
set -euo pipefail
out=${1:-out/cluster/calibrate_size_bridge_lab}
mkdir -p "$out"
threads=${SLURM_CPUS_PER_TASK:-1}   # one seed per rank at a time
config=$out/calibrate_size_bridge_lab.toml
sed -e "s|^threads_per_run = 1|threads_per_run = $threads|" \
    -e "s|^lab_diameter = 0.100|lab_diameter = 0.100\nverify_at_lab_size = true|" \
    experiments/lifting_cylinder/calibrate_size_bridge.toml > "$config"
resume=""
[ -e "$out/fit.log.h5" ] && resume=--resume
export OMP_NUM_THREADS=$threads
srun ./build/release/demcal calibrate "$config" -o "$out" $resume
