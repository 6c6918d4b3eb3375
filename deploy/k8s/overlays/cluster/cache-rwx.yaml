# A storage class that offers ReadWriteMany with POSIX locks (NFSv4, CephFS, EFS, Filestore...):
# name yours in storageClassName.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: pitwall-cache
spec:
  accessModes: [ReadWriteMany]
  resources:
    requests:
      storage: 50Gi
