# promtool test rules deploy/prometheus/mapfw.rules.test.yml: the rules of mapfw.rules.yml on
# made-up series, one case per rule that can fire, and the cases where it must not.
rule_files:
  - mapfw.rules.yml
evaluation_interval: 1m
tests:
  # Job 1 runs, then every worker dies at minute 10; job 2 stands still from the start.
  - interval: 1m
    input_series:
      - series: 'mapfw_workers_live'
        values: '2x9 0x20'
      - series: 'mapfw_shards{mapfw_job="1", state="pending"}'
        values: '10 9 8 7 6 5 4 3 2 1 1x20'
      - series: 'mapfw_shards{mapfw_job="1", state="completed"}'
        values: '0 1 2 3 4 5 6 7 8 9 9x20'
      - series: 'mapfw_shards{mapfw_job="2", state="pending"}'
        values: '5x30'
    alert_rule_test:
      - eval_time: 5m
        alertname: MapfwNoWorkerAlive
        exp_alerts: []
      - eval_time: 13m
        alertname: MapfwNoWorkerAlive
        exp_alerts:
          - exp_labels:
              severity: critical
            exp_annotations:
              summary: "mapfw: shards are waiting and no worker is alive"
      # Job 2 has not moved since it appeared (more than the rule's 5 minutes); job 1 moves.
      - eval_time: 10m
        alertname: MapfwJobStalled
        exp_alerts:
          - exp_labels:
              severity: warning
              mapfw_job: "2"
            exp_annotations:
              summary: "mapfw: job 2 has leased or completed no shard for 15 minutes"
      # Job 1 last moved at minute 9: still within 15 minutes plus 5 of pending at 25m...
      - eval_time: 25m
        alertname: MapfwJobStalled
        exp_alerts:
          - exp_labels:
              severity: warning
              mapfw_job: "2"
            exp_annotations:
              summary: "mapfw: job 2 has leased or completed no shard for 15 minutes"
      # ... and stalled at 30m.
      - eval_time: 30m
        alertname: MapfwJobStalled
        exp_alerts:
          - exp_labels:
              severity: warning
              mapfw_job: "2"
            exp_annotations:
              summary: "mapfw: job 2 has leased or completed no shard for 15 minutes"
          - exp_labels:
              severity: warning
              mapfw_job: "1"
            exp_annotations:
              summary: "mapfw: job 1 has leased or completed no shard for 15 minutes"
  # Weighted means: 8 episodes at CSR 1.0 and 24 at CSR 0.5 of one cell's two schemes.
  - interval: 1m
    input_series:
      - series: 'mapfw_csr_sum{mapfw_job="3", family="random", solver="pibt", model="none", agents="8", instance_scheme="a"}'
        values: '8'
      - series: 'mapfw_episodes{mapfw_job="3", family="random", solver="pibt", model="none", agents="8", instance_scheme="a"}'
        values: '8'
      - series: 'mapfw_csr_sum{mapfw_job="3", family="random", solver="pibt", model="none", agents="8", instance_scheme="b"}'
        values: '12'
      - series: 'mapfw_episodes{mapfw_job="3", family="random", solver="pibt", model="none", agents="8", instance_scheme="b"}'
        values: '24'
    promql_expr_test:
      - expr: mapfw:csr:weighted
        eval_time: 0m
        exp_samples:
          - labels: 'mapfw:csr:weighted{mapfw_job="3", family="random", solver="pibt", model="none", agents="8"}'
            value: 0.625
  # Errors: 3 of 10 results a minute refused.
  - interval: 1m
    input_series:
      - series: 'mapfw_shard_completions_total{outcome="accepted"}'
        values: '0+7x20'
      - series: 'mapfw_shard_completions_total{outcome="rejected"}'
        values: '0+3x20'
      - series: 'mapfw_leases_expired_total'
        values: '0x20'
    alert_rule_test:
      - eval_time: 20m
        alertname: MapfwErrorRate
        exp_alerts:
          - exp_labels:
              severity: warning
            exp_annotations:
              summary: "mapfw: more than 10% of shard results are refused or their leases expire"
