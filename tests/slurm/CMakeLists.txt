# sweep/slurm/local_cluster.sh with real slurmctld, slurmd and munged (label slurm; needs root and Debian's
# slurm-wlm and munge, skipped otherwise): a job array, a requeue, and a stop that leaves no daemon.
add_test(NAME slurm.local_cluster COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/local_cluster_test.sh)
set_tests_properties(slurm.local_cluster PROPERTIES LABELS slurm TIMEOUT 120 SKIP_RETURN_CODE 77)
