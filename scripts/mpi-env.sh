# Sourced before mpiexec: Open MPI refuses root without these, and -n > cores needs oversubscription.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# No Open MPI banner when ranks exit non-zero together (a bad input: sphve's one line and exit 2 say it).
export OMPI_MCA_orte_execute_quiet=1
