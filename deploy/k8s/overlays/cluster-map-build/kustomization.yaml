# The paper-grid Bahrain map built by 16 pods, 8 at a time, 2 CPUs each (16 workers), beside the
# service of overlays/cluster. Steps as in deploy/k8s/map-build/kustomization.yaml.
#
#   kubectl apply -k deploy/k8s/overlays/cluster-map-build
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../map-build
images:
  - name: pitwall
    newName: registry.example.com/pitwall
    newTag: "0.1.0"
patches:
  - path: shards.yaml
