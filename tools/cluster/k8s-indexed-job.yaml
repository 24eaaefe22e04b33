# `eval relations` as a Kubernetes Indexed Job: completion index i of N runs shard i/N and
# writes its report to a shared volume; `scenecheck merge /out/shard_*.json --json
# /out/relations.json` joins them afterwards (the same tables as one process).
# The image is one with scenecheck installed (cmake --install). Set N in three places:
# completions, parallelism and the --shard argument.
apiVersion: batch/v1
kind: Job
metadata:
  name: scenecheck-eval-relations
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: eval
          image: scenecheck:latest
          resources:
            requests: {cpu: "2", memory: 4Gi}
          command: ["/bin/sh", "-c"]
          args:
            - >-
              scenecheck eval relations --mix broad --scenes 3000 --seed 1 --jobs 2
              --shard "${JOB_COMPLETION_INDEX}/8"
              --json "/out/shard_${JOB_COMPLETION_INDEX}.json"
          volumeMounts:
            - {name: out, mountPath: /out}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: scenecheck-results}
