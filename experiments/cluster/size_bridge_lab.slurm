#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# A Slurm job running the lab's answer (experiments/lifting_cylinder/calibrate_lab_size.toml): the
# fit at 30 mm, the fitted value at 30, 45 and 60 mm, more seeds (100 mm among the sizes) until the
# simulations' part of the bridged value's interval is within +-0.03, then the 100 mm test at the
# bridged value. `demcal calibrate` under srun/mpirun runs the search on every rank in lockstep,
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
config=$out/calibrate_lab_size.toml
sed -e "s|^threads_per_run = 1|threads_per_run = $threads|" experiments/lifting_cylinder/calibrate_lab_size.toml > "$config"
resume=""
[ -e "$out/evaluations.csv" ] && resume=--resume
export OMP_NUM_THREADS=$threads
srun ./build/release/demcal calibrate "$config" -o "$out" $resume
