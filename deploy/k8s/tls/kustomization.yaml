# The base with TLS: the coordinator serves TLS with the certificate in the
# Secret mapfw-tls (tls.crt, tls.key), and workers and probes verify it with
# its ca.crt. The certificate must name mapfw-coordinator (the Service the
# workers dial) and 127.0.0.1 (the probes): see docs/deploy.md.
#   kubectl apply -k deploy/k8s/tls
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../base
patches:
  - path: coordinator-tls.yaml
    target:
      kind: StatefulSet
      name: mapfw-coordinator
  - path: worker-tls.yaml
    target:
      kind: Deployment
      name: mapfw-worker
