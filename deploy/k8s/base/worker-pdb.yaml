# Node drains and cluster upgrades evict at most a quarter of the workers at a
# time (a worker's leases go back at once, but the job should keep running).
# The coordinator has none on purpose: with one replica, a budget of zero
# disruptions would block every node drain until someone intervened.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: mapfw-worker
spec:
  maxUnavailable: 25%
  selector:
    matchLabels:
      app.kubernetes.io/name: mapfw
      app.kubernetes.io/component: worker
