# The Pitwall service: one pod running `pitwall serve` (docker/Dockerfile's image), its
# database and its map cache on persistent volumes. docs/deploy.md.
#
#   kubectl apply -k deploy/k8s/base                  # one node (kind, minikube, k3s)
#   kubectl apply -k deploy/k8s/overlays/cluster      # several nodes: the cache shared with map builds
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - pvc.yaml
  - deployment.yaml
  - service.yaml
images:
  - name: pitwall
    newTag: latest
