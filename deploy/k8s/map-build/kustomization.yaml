# A lap-time map built by many pods (docs/deploy.md, "A sharded map build"): an Indexed Job whose
# pod i solves shard i+1 of N (`pitwall map build --shard-count N`, JOB_COMPLETION_INDEX = i), each
# into its own shard database on the shared cache volume, then a Job that merges the shards and
# fits the map into the cache's maps/, where the service finds it. The merge Job is created
# suspended; it is resumed once every shard is done:
#
#   kubectl apply -k deploy/k8s/map-build
#   kubectl wait --for=condition=complete --timeout=2h job/pitwall-map-shards
#   kubectl patch job/pitwall-map-merge --type=merge -p '{"spec":{"suspend":false}}'
#   kubectl wait --for=condition=complete --timeout=10m job/pitwall-map-merge
#
# Needs the service's volumes (deploy/k8s/base: the PVC pitwall-cache). The build: the args of
# job-shards.yaml; the shard count: its completions and --shard-count, which must agree.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - configmap.yaml
  - job-shards.yaml
  - job-merge.yaml
images:
  - name: pitwall
    newTag: latest
