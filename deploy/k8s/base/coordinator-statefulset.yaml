# The coordinator. A StatefulSet, not a Deployment: it runs at most one pod at
# a time on its volume (SQLite must never be opened by two coordinators), and a
# replaced pod finds the same volume, so the jobs carry on where they stopped.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mapfw-coordinator
spec:
  serviceName: mapfw-coordinator-pods
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: mapfw
      app.kubernetes.io/component: coordinator
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mapfw
        app.kubernetes.io/component: coordinator
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # SIGTERM: health turns NOT_SERVING and no new leases go out for
      # --drain-ms, so results in flight still land; well inside the grace period.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: coordinator
          image: mapfw:latest
          imagePullPolicy: IfNotPresent
          args: ["serve", "--db", "/data/mapfw.sqlite", "--bind", "0.0.0.0", "--port", "50051",
                 "--token-file", "/run/secrets/mapfw/token",
                 "--metrics-bind", "0.0.0.0", "--metrics-port", "9464", "--metrics-token-file", "/run/secrets/mapfw/metrics-token",
                 "--drain-ms", "5000"]
          # /metrics listens on the pod's address for the cluster's Prometheus, behind the
          # metrics token (HTTP basic auth; the scrape config's basic_auth.password_file).
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9464
          # grpc.health.v1 through `mapfw health` (it speaks TLS too, which
          # Kubernetes' own grpc probe cannot). SERVING: ready and alive.
          startupProbe:
            exec:
              command: ["/usr/local/bin/mapfw", "health", "--coordinator", "127.0.0.1:50051", "--quiet"]
            periodSeconds: 2
            timeoutSeconds: 5
            failureThreshold: 150   # opening and migrating a large database may take minutes
          readinessProbe:
            exec:
              command: ["/usr/local/bin/mapfw", "health", "--coordinator", "127.0.0.1:50051", "--quiet"]
            periodSeconds: 5
            timeoutSeconds: 5
          livenessProbe:
            exec:
              command: ["/usr/local/bin/mapfw", "health", "--coordinator", "127.0.0.1:50051", "--quiet"]
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
          volumeMounts:
            - name: data
              mountPath: /data
            - name: token
              mountPath: /run/secrets/mapfw
              readOnly: true
      volumes:
        - name: token
          secret:
            secretName: mapfw-token
            defaultMode: 288   # 0440: the mapfw user reads it through fsGroup; others cannot
            # token: the RPC token; metrics-token: the password of /metrics (docs/deploy.md)
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 20Gi
