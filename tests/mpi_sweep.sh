#!/usr/bin/env bash
# mpirun -n 2 on a tiny sweep gives the same results.csv as a serial run (wall times aside).
# Usage: tests/mpi_sweep.sh path/to/granseg (built with --features mpi)
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=true OMPI_MCA_btl=vader,self
"$bin" sweep "$here/mpi_sweep.toml" --out "$work/serial" --quiet --jobs 1
mpirun -n 2 "$bin" sweep "$here/mpi_sweep.toml" --out "$work/mpi" --quiet
# Drop the wall_seconds column (found by name) before comparing.
strip() { python3 -c 'import csv,sys
rows=[r for r in csv.reader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
i=rows[0].index("wall_seconds")
print("\n".join(",".join(r[:i]+r[i+1:]) for r in rows))' "$1"; }
if [ "$(strip "$work/serial/results.csv")" = "$(strip "$work/mpi/results.csv")" ] && [ "$(ls "$work/mpi/points" | wc -l)" = 4 ]; then
  echo "mpi: 1 passed, 0 failed"
else
  echo "mpi: 0 passed, 1 failed"
  diff <(strip "$work/serial/results.csv") <(strip "$work/mpi/results.csv") || true
  exit 1
fi
