# mapfw service: a coordinator, scalable workers, Prometheus and Grafana (docs/deploy.md).
#   openssl rand -hex 24 > deploy/mapfw_token && chmod 600 deploy/mapfw_token                   # RPC token
#   openssl rand -hex 24 > deploy/mapfw_metrics_token && chmod 600 deploy/mapfw_metrics_token   # /metrics password
#   docker compose -p mapfw up -d --scale worker=8        # (or docker-compose, v1.29: the same file)
#   mapfw submit --coordinator 127.0.0.1:50051 --token-file deploy/mapfw_token --family random --agents 8,16,32 --solver pibt
#   Grafana: http://127.0.0.1:3000 (dashboard "mapfw service"), Prometheus: http://127.0.0.1:9090
# scripts/deploy-check.sh runs this file for real (build, --scale, SIGKILLed workers, Prometheus).
# Host ports, token files and the image can be set from the environment (defaults after ':-').
# No top-level `name:` (Compose v1 refuses it): name the project with -p or COMPOSE_PROJECT_NAME.

services:
  coordinator:
    image: ${MAPFW_IMAGE:-mapfw:latest}
    build:
      context: .
      dockerfile: deploy/Dockerfile
    # The entrypoint copies the secrets to /run/mapfw, readable by the mapfw user only.
    # /metrics listens on the compose network for Prometheus, behind its own password, and is
    # not published on the host.
    command: ["serve", "--db", "/data/mapfw.sqlite", "--bind", "0.0.0.0", "--port", "50051",
              "--token-file", "/run/mapfw/mapfw_token",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9464", "--metrics-token-file", "/run/mapfw/mapfw_metrics_token",
              "--drain-ms", "5000"]
    # grpc.health.v1: SERVING while it accepts work, NOT_SERVING while it drains.
    healthcheck:
      test: ["CMD", "/usr/local/bin/mapfw", "health", "--coordinator", "127.0.0.1:50051", "--quiet"]
      interval: 5s
      timeout: 5s
      retries: 3
      start_period: 60s
    volumes:
      - coordinator-data:/data
    tmpfs:
      - /run/mapfw
    secrets:
      - mapfw_token
      - mapfw_metrics_token
    ports:
      - "127.0.0.1:${MAPFW_GRPC_PORT:-50051}:50051"
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s      # --drain-ms, then the coordinator stops

  worker:
    image: ${MAPFW_IMAGE:-mapfw:latest}
    build:
      context: .
      dockerfile: deploy/Dockerfile
    # No container name and no host ports, so `--scale worker=N` can start N of them.
    command: ["work", "--coordinator", "coordinator:50051", "--token-file", "/run/mapfw/mapfw_token",
              "--threads", "1", "--cache-dir", "/data/cache"]
    tmpfs:
      - /run/mapfw
    secrets:
      - mapfw_token
    depends_on:
      coordinator:
        condition: service_healthy
    restart: unless-stopped
    stop_signal: SIGTERM        # a worker gives its lease back and exits
    stop_grace_period: 30s

  prometheus:
    image: prom/prometheus:v2.45.0
    # Reads the scrape password from the secret, which keeps the host file's owner and 0600
    # mode: as root inside its container (prom/prometheus runs as nobody otherwise).
    user: "0:0"
    volumes:
      - ./deploy/prometheus:/etc/prometheus:ro     # prometheus.yml and mapfw.rules.yml
    secrets:
      - mapfw_metrics_token
    ports:
      - "127.0.0.1:${MAPFW_PROMETHEUS_PORT:-9090}:9090"
    depends_on:
      - coordinator
    restart: unless-stopped

  grafana:
    image: grafana/grafana:10.0.3
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /var/lib/grafana/dashboards/mapfw.json
    volumes:
      - ./deploy/grafana/provisioning:/etc/grafana/provisioning:ro
      - ./deploy/grafana/dashboards:/var/lib/grafana/dashboards:ro
    ports:
      - "127.0.0.1:${MAPFW_GRAFANA_PORT:-3000}:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

volumes:
  coordinator-data: {}

secrets:
  mapfw_token:
    file: ${MAPFW_TOKEN_FILE:-./deploy/mapfw_token}
  mapfw_metrics_token:
    file: ${MAPFW_METRICS_TOKEN_FILE:-./deploy/mapfw_metrics_token}
