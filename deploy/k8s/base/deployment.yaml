# `pitwall serve` as the image's CMD runs it (docker/Dockerfile), as user 10001 with a read-only
# root filesystem: it writes only to its volumes (the database, the map cache, /tmp).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pitwall
spec:
  replicas: 1  # one writer of one SQLite file: never two pods
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app.kubernetes.io/name: pitwall
      app.kubernetes.io/component: service
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pitwall
        app.kubernetes.io/component: service
    spec:
      # SIGTERM: stop accepting, leave running jobs queued with their points stored, stop the
      # workers, close the database (docs/service.md); 60 s as docker/compose.yaml.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001  # the volumes are writable by the pitwall user
        fsGroupChangePolicy: OnRootMismatch  # no recursive chown of a full volume at every start
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: pitwall
          image: pitwall
          args: [serve, --host, 0.0.0.0, --port, "8080", --db, /var/lib/pitwall/pitwall.db]
          ports:
            - name: http
              containerPort: 8080
          env:
            # Solver workers: 0 is one per CPU of the container's limit (api/cpu_budget.hpp).
            - name: PITWALL_WORKERS
              value: "0"
            - name: PITWALL_QUEUE_LIMIT
              value: "16"
            - name: PITWALL_TIME_LIMIT_S
              value: "120"
            # Writes need `Authorization: Bearer <token>` once the Secret exists:
            #   kubectl create secret generic pitwall-token --from-literal=token=...
            - name: PITWALL_TOKEN
              valueFrom:
                secretKeyRef:
                  name: pitwall-token
                  key: token
                  optional: true
          # The CPU limit is the worker count; a worker's solve takes 50-200 MB, a full-race
          # solve (POST /v1/races/direct) up to 1.9 GB (docs/benchmarks.md).
          resources:
            requests:
              cpu: "2"
              memory: 2Gi
            limits:
              cpu: "2"
              memory: 6Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: [ALL]
          # Alive: restart only when /healthz stops answering. Ready: /readyz, which fails while
          # the database cannot be written, the workers are down or the queue is full (load: the
          # pod leaves the Service's endpoints until it drains, it is not restarted).
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 10
            periodSeconds: 30
            timeoutSeconds: 5
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          volumeMounts:
            - name: data
              mountPath: /var/lib/pitwall
            - name: cache
              mountPath: /var/lib/pitwall/cache
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: pitwall-data
        - name: cache
          persistentVolumeClaim:
            claimName: pitwall-cache
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
