# Sourced by the mpirun tests (test_render.sh, test_bricks.sh), called as
#   SCRIPT MPIEXEC VOLRENDER_MPI VOLRENDER WORKDIR
# Sets mpiexec, vmpi, vr, work (emptied), root; fail records a failure, mpi runs volrender-mpi.
mpiexec=$1 vmpi=$2 vr=$3 work=$4
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
rm -rf "$work" && mkdir -p "$work" || exit 1
failures=0
fail() { echo "$(basename "$0"): FAILED: $*" >&2; failures=$((failures + 1)); }
# -q: without it mpirun adds its own banner when a rank exits non-zero.
mpi() { local np=$1; shift; "$mpiexec" -q -np "$np" --oversubscribe "$vmpi" "$@"; }
