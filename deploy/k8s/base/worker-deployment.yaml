# Workers: stateless, as many as the cluster gives (kubectl scale, or the
# HorizontalPodAutoscaler in worker-hpa.yaml). SIGTERM makes a worker hand its
# leases back at once and exit 0, so scaling down or draining a node loses no
# work and waits for no lease to expire.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mapfw-worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: mapfw
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mapfw
        app.kubernetes.io/component: worker
    spec:
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: worker
          image: mapfw:latest
          imagePullPolicy: IfNotPresent
          args: ["work", "--coordinator", "mapfw-coordinator:50051", "--token-file", "/run/secrets/mapfw/token",
                 "--threads", "1", "--cache-dir", "/cache"]
          # CPU requests are what the autoscaler's utilisation is measured against.
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: cache
              mountPath: /cache
            - name: token
              mountPath: /run/secrets/mapfw
              readOnly: true
      volumes:
        - name: cache   # fetched models, verified by hash on first use
          emptyDir: {}
        - name: token
          secret:
            secretName: mapfw-token
            defaultMode: 288   # 0440
            items:             # the RPC token only, not the coordinator's metrics password
              - key: token
                path: token
