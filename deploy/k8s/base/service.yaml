# Inside the cluster at http://pitwall:8080 (the API under /v1, the dashboard at /). Put a TLS
# ingress in front for other clients; `pitwall serve` on 0.0.0.0 answers any Host name.
apiVersion: v1
kind: Service
metadata:
  name: pitwall
spec:
  selector:
    app.kubernetes.io/name: pitwall
    app.kubernetes.io/component: service
  ports:
    - name: http
      port: 8080
      targetPort: http
