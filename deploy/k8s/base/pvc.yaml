# The SQLite database (pitwall.db with its -wal and -shm, and pitwall.db.files/: stored tracks,
# cars, rules, grids and the service's map-build databases). SQLite needs a local disk's locks:
# ReadWriteOnce, one pod (the Deployment's strategy is Recreate).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: pitwall-data
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 10Gi
---
# PITWALL_CACHE_DIR: fitted maps (maps/) and CLI map builds (builds/, map-builds/). The map-build
# Jobs (deploy/k8s/map-build) write their shards and the fitted map here, where the service finds
# it. ReadWriteOnce serves one node; on several nodes overlays/cluster makes it ReadWriteMany.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: pitwall-cache
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 20Gi
