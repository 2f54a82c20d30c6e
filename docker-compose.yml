# mapfw service: a coordinator, scalable workers, Prometheus and Grafana.
#   openssl rand -hex 24 > deploy/mapfw_token     # the shared secret (never on a command line)
#   docker compose up -d --scale worker=8
#   MAPFW_TOKEN=$(cat deploy/mapfw_token) mapfw submit --coordinator 127.0.0.1:50051 --family random --agents 8,16,32 --solver pibt
#   Grafana: http://127.0.0.1:3000 (dashboard "mapfw service"), Prometheus: http://127.0.0.1:9090
name: mapfw

services:
  coordinator:
    image: mapfw:latest
    build:
      context: .
      dockerfile: deploy/Dockerfile
    command: ["serve", "--db", "/data/mapfw.sqlite", "--bind", "0.0.0.0", "--port", "50051",
              "--metrics-bind", "0.0.0.0", "--metrics-port", "9464", "--token-file", "/run/secrets/mapfw_token", "--drain-ms", "5000"]
    # grpc.health.v1: SERVING while it accepts work, NOT_SERVING while it drains.
    healthcheck:
      test: ["CMD", "/usr/local/bin/mapfw", "health", "--coordinator", "127.0.0.1:50051", "--quiet"]
      interval: 10s
      timeout: 5s
      start_period: 60s
    volumes:
      - coordinator-data:/data
    secrets:
      - mapfw_token
    ports:
      - "127.0.0.1:50051:50051"
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s      # --drain-ms, then the coordinator stops

  worker:
    image: mapfw:latest
    build:
      context: .
      dockerfile: deploy/Dockerfile
    # No container name and no host ports, so `--scale worker=N` can start N of them.
    command: ["work", "--coordinator", "coordinator:50051", "--token-file", "/run/secrets/mapfw_token",
              "--threads", "1", "--cache-dir", "/data/cache"]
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
    volumes:
      - ./deploy/prometheus.yml:/etc/prometheus/prometheus.yml:ro
    ports:
      - "127.0.0.1:9090:9090"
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
      - "127.0.0.1:3000:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

volumes:
  coordinator-data: {}

secrets:
  mapfw_token:
    file: ./deploy/mapfw_token
