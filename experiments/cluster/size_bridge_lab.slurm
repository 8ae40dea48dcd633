#!/bin/bash
# A Slurm job running the size-bridged calibration with the lab's cylinder itself
# (experiments/lifting_cylinder/calibrate_size_bridge.toml with verify_at_lab_size = true): the fit
# at 30 mm, the fitted value at 45, 60 and 100 mm, and the measured 100 mm angle beside the
# extrapolated one. One node: `demcal calibrate` runs a candidate's seeds side by side on threads
# (not MPI ranks), each seed with threads_per_run OpenMP threads. Submit from the repository root:
#   sbatch experiments/cluster/size_bridge_lab.slurm [OUT_DIR]
# Resubmitting continues from the logs in OUT_DIR (--resume is added when they exist).
#SBATCH --job-name=demcal-size-bridge
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=32
#SBATCH --time=24:00:00
#SBATCH --output=demcal-size-bridge-%j.out
set -euo pipefail
out=${1:-out/cluster/calibrate_size_bridge_lab}
mkdir -p "$out"
threads=$(( ${SLURM_CPUS_PER_TASK:-2} / 2 ))   # two seeds side by side
[ "$threads" -ge 1 ] || threads=1
config=$out/calibrate_size_bridge_lab.toml
sed -e "s|^threads_per_run = 1|threads_per_run = $threads|" \
    -e "s|^lab_diameter = 0.100|lab_diameter = 0.100\nverify_at_lab_size = true|" \
    experiments/lifting_cylinder/calibrate_size_bridge.toml > "$config"
resume=""
[ -e "$out/fit.log.h5" ] && resume=--resume
export OMP_NUM_THREADS=$threads
srun ./build/release/demcal calibrate "$config" -o "$out" $resume
