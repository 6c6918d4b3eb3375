# The service on a cluster of several nodes: the map cache on a ReadWriteMany volume, so that
# map-build pods on any node write their shards and maps where the service reads them (the
# database stays ReadWriteOnce: SQLite wants one node's locks), the image from a registry, and
# four CPUs (four solver workers).
#
#   kubectl apply -k deploy/k8s/overlays/cluster
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
images:
  - name: pitwall
    newName: registry.example.com/pitwall
    newTag: "0.1.0"
patches:
  - path: cache-rwx.yaml
  - path: resources.yaml
