# Pod i of N solves every N-th chain of the grid from the (i+1)-th into
# $PITWALL_CACHE_DIR/builds/<map id>.shard-<i+1>-of-<N>.db, resumably: a pod that is evicted or
# fails is replaced and its successor solves only the points not stored.
apiVersion: batch/v1
kind: Job
metadata:
  name: pitwall-map-shards
  labels:
    app.kubernetes.io/name: pitwall
    app.kubernetes.io/component: map-build
spec:
  completionMode: Indexed
  completions: 4   # = --shard-count below
  parallelism: 4   # pods at once; fewer than completions queues the rest
  backoffLimitPerIndex: 3
  podFailurePolicy:
    rules:
      # Exit 2 is bad input (a flag, a name, a grid): no retry will fix it.
      - action: FailJob
        onExitCodes:
          containerName: pitwall
          operator: In
          values: [2]
      # Evicted or preempted: not the shard's fault; the replacement resumes it.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
            status: "True"
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pitwall
        app.kubernetes.io/component: map-build
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch  # no recursive chown of a full volume at every start
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: pitwall
          image: pitwall
          # The build's inputs, as for `pitwall map build` on one machine: the paper's grid
          # (17 880 points, ~58 worker-minutes); --no-fit: the merge Job fits. Workers: one per
          # CPU of the limit below (no --jobs). A map that exists already (shipped, like the
          # default grid's, or in this build's folder) is not rebuilt without --force.
          args: [map, build, --track, bahrain, --grid, paper, --shard-count, "4", --no-fit]
          envFrom:
            - configMapRef:
                name: pitwall-map-build
          # A worker's lap solve takes 50-200 MB; the CPU limit is the worker count.
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          volumeMounts:
            - name: cache
              mountPath: /var/lib/pitwall/cache
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: cache
          persistentVolumeClaim:
            claimName: pitwall-cache
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
