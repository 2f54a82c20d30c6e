# More workers while a job keeps them busy, fewer when they idle (an idle
# worker only polls for leases). The HPA owns the replica count once applied:
# change minReplicas/maxReplicas here, or delete it to use kubectl scale.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: mapfw-worker
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: mapfw-worker
  minReplicas: 1
  maxReplicas: 32
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300   # a job between shards is not an idle fleet
