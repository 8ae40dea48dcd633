#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# A Slurm job running `demcal sensitivity` (or `demcal sweep`) across nodes: one MPI rank per
# evaluation slot. Submit from the repository root:
#   sbatch experiments/cluster/sensitivity.slurm experiments/sensitivity/aor_morris.toml
#
# How the cores are shared: every rank runs `[evaluation] parallel_runs` evaluations at once
# (0 = its cores / threads_per_run), each with `threads_per_run` OpenMP threads. With one rank per
# core (--ntasks-per-node = cores, --cpus-per-task=1) and the defaults, every core runs one
# evaluation. For larger scenes, give each rank several cores and set threads_per_run to match
# --cpus-per-task (then one evaluation per rank).
#
# Rank 0 hands the points out one at a time and writes the one log (sensitivity.log.h5 /
# sweep.log.h5) the moment each result arrives; the other ranks write nothing but their packings
# and piles. If the job is killed or a node dies, resubmit the same script: --resume is added when
# the log exists, and only the missing points run. The results are the same as on one process:
# each point depends only on the config, its seeds and threads_per_run.
#SBATCH --job-name=demcal-sensitivity
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
#SBATCH --output=demcal-%j.out
set -euo pipefail
config=${1:?usage: sbatch experiments/cluster/sensitivity.slurm STUDY.toml [OUT_DIR] [sweep|sensitivity]}
out=${2:-out/cluster/$(basename "$config" .toml)}
command=${3:-sensitivity}
log=$out/$command.log.h5
resume=""
[ -e "$log" ] && resume=--resume
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_PROC_BIND=true
# srun starts the ranks (PMI); `mpirun` works the same inside an allocation
srun --mpi=pmix ./build/release/demcal "$command" "$config" -o "$out" $resume
