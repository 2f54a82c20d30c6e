# Prometheus configuration of the compose stack (mounted at /etc/prometheus): scrapes the
# coordinator's /metrics (`mapfw serve --metrics-port 9464 --metrics-token-file ...`) with HTTP
# basic auth, the password being the metrics token (the compose secret mapfw_metrics_token;
# any user name), and loads the alerting and recording rules beside this file.
# Labels the coordinator sets itself (mapfw_job, family, solver, model, ...) never collide with
# Prometheus's own target labels (job, instance): docs/deploy.md, "Metrics".
global:
  scrape_interval: 5s
  evaluation_interval: 5s

rule_files:
  - /etc/prometheus/mapfw.rules.yml

scrape_configs:
  - job_name: mapfw-coordinator
    metrics_path: /metrics
    basic_auth:
      username: prometheus
      password_file: /run/secrets/mapfw_metrics_token
    static_configs:
      - targets: ["coordinator:9464"]
