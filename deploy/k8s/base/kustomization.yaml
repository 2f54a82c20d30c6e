# mapfw on Kubernetes: one coordinator (StatefulSet, its SQLite file and shard
# files on a persistent volume), workers (Deployment, scaled by hand or by the
# HorizontalPodAutoscaler), Services for gRPC and /metrics, a PodDisruptionBudget.
# The token (and, with ../tls, the TLS material) are Secrets you create first:
# see docs/deploy.md.
#   kubectl apply -k deploy/k8s/base
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: mapfw
resources:
  - coordinator-statefulset.yaml
  - coordinator-service.yaml
  - worker-deployment.yaml
  - worker-hpa.yaml
  - worker-pdb.yaml
