# Kubernetes Indexed Job: completions = shards; each pod generates shard
# JOB_COMPLETION_INDEX of the dataset into a shared volume. Retried pods resume.
#   kubectl apply -f scripts/batch/k8s_generate_job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: bmlicap-generate
spec:
  completionMode: Indexed
  completions: 64
  parallelism: 16
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          image: bmlicap:latest   # an image with bmlicap installed (built from this repository)
          command: ["sh", "-c"]
          args:
            - exec bmlicap --threads 4 generate --config /config/generate.yaml --out /data/train
              --shard "${JOB_COMPLETION_INDEX}/64" --resume
          resources:
            requests: {cpu: "4", memory: 4Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: config, mountPath: /config}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: bmlicap-data}
        - name: config
          configMap: {name: bmlicap-generate-config}
