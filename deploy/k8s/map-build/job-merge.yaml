# Merges the shard databases of the build folder (their inputs from their own records: no input
# flag) into one build database beside them, and fits the map into the cache's maps/ folder,
# where `pitwall serve` finds it (POST /v1/maps then answers 200 without a solve). Created
# suspended: resume it when the shards Job is complete (kustomization.yaml). A merge that lacks
# points fails (exit 2) naming the shards that lack them.
apiVersion: batch/v1
kind: Job
metadata:
  name: pitwall-map-merge
  labels:
    app.kubernetes.io/name: pitwall
    app.kubernetes.io/component: map-build
spec:
  suspend: true
  backoffLimit: 2
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          containerName: pitwall
          operator: In
          values: [2]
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
          args: [map, merge, $(PITWALL_CACHE_DIR)/builds, --out-dir, /var/lib/pitwall/cache/maps]
          envFrom:
            - configMapRef:
                name: pitwall-map-build
          # The fit is one process (a default-grid fit takes seconds, the paper grid's ~20 s).
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "1"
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
