# Kubernetes Indexed Job: the Slurm array job's counterpart (tools/cluster/README.md).
# Pod with completion index i (0-based, JOB_COMPLETION_INDEX) runs `gapf run ... --shard (i+1)/N`,
# N = completions (keep GAPF_SHARDS equal to it). Every pod reads the batch and writes its own
# sequences' outputs into one shared volume (ReadWriteMany), so the tree ends up whole.
# A failed pod is retried with the same index (backoffLimit); its rerun skips the sequences whose
# path.json exists. Edit image, volume claim and paths to fit the cluster.
apiVersion: batch/v1
kind: Job
metadata:
  name: gapf-run
  labels:
    app: gapf
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimit: 8
  template:
    metadata:
      labels:
        app: gapf
    spec:
      restartPolicy: Never
      containers:
        - name: gapf
          image: registry.example.org/gapf:latest
          env:
            - name: GAPF_SHARDS
              value: "4"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec gapf run --input /data/batch --out /data/out --model /opt/gapf/models/gapf-yolov8n.onnx
              --mission /data/mission.json --no-timings --quiet
              --shard "$((JOB_COMPLETION_INDEX + 1))/${GAPF_SHARDS}"
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: gapf-data
