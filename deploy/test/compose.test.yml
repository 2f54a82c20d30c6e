# Overrides of docker-compose.yml for scripts/deploy-check.sh: Prometheus from the image that
# deploy/test/prometheus.Dockerfile builds (no registry here to pull prom/prometheus from).
# Everything else (the mapfw image, ports, token files) comes from the environment that
# docker-compose.yml reads.
services:
  prometheus:
    image: ${MAPFW_PROMETHEUS_IMAGE:-localhost/mapfw-check-prometheus:latest}
