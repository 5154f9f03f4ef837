# The cohort workflow on a real single-node Slurm (tools/workflow): label `cluster`.
# Exit 77 (skip) outside CI when Slurm, munge or Snakemake is missing or cannot start; under CI=true
# that is a failure. Run alone: it starts its own daemons and submits jobs that use every core.
add_test(NAME cluster_workflow
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_workflow_test.sh $<TARGET_FILE:jointsynth> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_workflow PROPERTIES LABELS cluster SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 1200)
