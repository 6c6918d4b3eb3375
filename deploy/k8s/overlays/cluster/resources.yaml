apiVersion: apps/v1
kind: Deployment
metadata:
  name: pitwall
spec:
  template:
    spec:
      containers:
        - name: pitwall
          resources:
            requests:
              cpu: "4"
              memory: 4Gi
            limits:
              cpu: "4"
              memory: 10Gi
