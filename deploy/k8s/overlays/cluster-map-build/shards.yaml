# completions and --shard-count must agree (tests/deploy/k8s.mjs checks it).
apiVersion: batch/v1
kind: Job
metadata:
  name: pitwall-map-shards
spec:
  completions: 16
  parallelism: 8
  template:
    spec:
      containers:
        - name: pitwall
          args: [map, build, --track, bahrain, --grid, paper, --shard-count, "16", --no-fit]
