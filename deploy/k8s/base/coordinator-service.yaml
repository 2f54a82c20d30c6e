# mapfw-coordinator: the stable address of workers and clients (gRPC) and of
# Prometheus (metrics). mapfw-coordinator-pods: the StatefulSet's governing
# headless Service (a DNS name per pod).
apiVersion: v1
kind: Service
metadata:
  name: mapfw-coordinator   # scraped through the pod's prometheus.io annotations, not here (once)
spec:
  selector:
    app.kubernetes.io/name: mapfw
    app.kubernetes.io/component: coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
---
apiVersion: v1
kind: Service
metadata:
  name: mapfw-coordinator-pods
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: mapfw
    app.kubernetes.io/component: coordinator
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
