# A real single-node SLURM (issue 18): slurmctld, slurmd and munged started on localhost for the
# test, a crackle sweep's job array submitted with sbatch --wait (slurm_local.sh). Skipped (exit 77)
# where SLURM is not installed or does not start within 60 s; .ci/test requires it.
add_test(NAME Cluster.RealSlurmRunsTheJobArray
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_local.sh ${CRACKLE_EXE} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(Cluster.RealSlurmRunsTheJobArray PROPERTIES
  LABELS scene SKIP_RETURN_CODE 77 TIMEOUT 600 PROCESSORS 2 RUN_SERIAL TRUE)
