"""evade.sweep: seed and hyperparameter sweeps of `evade train` on Optuna.

    python3 -m evade.sweep create --study NAME --storage URL --space FILE.json
    python3 -m evade.sweep worker --study NAME --storage URL [--trials N] [--threads K]
    python3 -m evade.sweep report --study NAME --storage URL [--plot FILE.png] [--json FILE]
    python3 -m evade.sweep heldout --study NAME --storage URL [--json FILE] [--threads K]
    python3 -m evade.sweep slurm  --study NAME --storage URL --array N [--time 02:00:00] > job.sh

Pure Python on Debian's python3-optuna (and python3-psycopg2 for PostgreSQL); it drives the
`evade` binary as a subprocess and needs no native extension. docs/sweeps.md has the details.
"""
