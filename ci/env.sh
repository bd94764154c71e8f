# Environment for running MPI jobs as root on these machines (sourced by the ci/ scripts).
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_pml=ob1
export OMPI_MCA_btl=self,vader
export OMPI_MCA_rmaps_base_oversubscribe=1
export PATH="$HOME/.cargo/bin:$PATH"
