# Batches on a real scheduler (tools/cluster/): a one-node Slurm cluster stood up by the test
# (root, Debian's slurm-wlm and munge; skipped with a message where it cannot start), and a
# structure check of the Kubernetes Indexed Job manifest (no Kubernetes cluster here).
add_test(NAME cluster.slurm_array_job
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:gapf> $<TARGET_FILE:gapf-render> ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster.slurm_array_job PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE LABELS slow)
add_test(NAME cluster.kubernetes_manifest_structure
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_k8s_manifest.py ${PROJECT_SOURCE_DIR}/tools/cluster/gapf-indexed-job.yaml)
# Debian's python3 (python3-yaml), not a python3 that PATH may put first.
