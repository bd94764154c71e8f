# Environment for running MPI jobs as root on these machines (sourced by the ci/ scripts).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_pml=ob1
export OMPI_MCA_btl=self,vader
export OMPI_MCA_rmaps_base_oversubscribe=1
export PATH="$HOME/.cargo/bin:$PATH"

# mpirun_isolated ARGS...: mpirun ARGS... with an OpenMPI session directory of its own (a
# fresh folder under /tmp as TMPDIR and orte_tmpdir_base, removed afterwards). Otherwise all
# jobs of a user share /tmp/ompi.<host>.<uid>, which a job that ends removes when it is
# empty, and a job starting at that moment (another script, a test suite) can fail in
# orte_init ("A call to mkdir was unable to create the desired directory"). Directly under
# /tmp: the socket paths OpenMPI creates in it must stay under ~100 bytes.
mpirun_isolated() {
  local session rc=0
  session=$(mktemp -d /tmp/ompi-XXXXXX)
  TMPDIR=$session OMPI_MCA_orte_tmpdir_base=$session mpirun "$@" || rc=$?
  rm -rf "$session"
  return "$rc"
}
