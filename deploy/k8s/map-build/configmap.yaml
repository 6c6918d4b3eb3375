# Where this build keeps its shard databases: a folder of its own on the cache volume, so that a
# merge of the folder takes this build's shards and no other's. Both Jobs read it.
apiVersion: v1
kind: ConfigMap
metadata:
  name: pitwall-map-build
data:
  PITWALL_CACHE_DIR: /var/lib/pitwall/cache/map-builds/bahrain-paper
  OPENBLAS_NUM_THREADS: "1"
