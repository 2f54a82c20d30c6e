# Prometheus scrape configuration of the compose stack: the coordinator's
# /metrics (prometheus-cpp pull endpoint, `mapfw serve --metrics-port 9464`).
global:
  scrape_interval: 5s
  evaluation_interval: 5s

scrape_configs:
  - job_name: mapfw-coordinator
    metrics_path: /metrics
    static_configs:
      - targets: ["coordinator:9464"]
