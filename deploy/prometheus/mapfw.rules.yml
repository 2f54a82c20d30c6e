# Recording and alerting rules for the coordinator's metrics (docs/deploy.md, "Metrics"),
# loaded by deploy/prometheus/prometheus.yml; `promtool check rules` and `promtool test rules
# deploy/prometheus/mapfw.rules.test.yml` check them (scripts/deploy-check.sh runs both).
groups:
  - name: mapfw-recording
    rules:
      # Success rates weighted by episodes, per cell of a results table.
      - record: mapfw:csr:weighted
        expr: >
          sum by (mapfw_job, family, solver, model, agents) (mapfw_csr_sum)
          / sum by (mapfw_job, family, solver, model, agents) (mapfw_episodes)
      - record: mapfw:isr:weighted
        expr: >
          sum by (mapfw_job, family, solver, model, agents) (mapfw_isr_sum)
          / sum by (mapfw_job, family, solver, model, agents) (mapfw_episodes)
      # Shards still to do, per job.
      - record: mapfw:shards_open
        expr: sum by (mapfw_job) (mapfw_shards{state=~"pending|leased"})

  - name: mapfw-alerts
    rules:
      - alert: MapfwNoWorkerAlive
        # Work is queued but no worker has called in within one lease period.
        expr: sum(mapfw:shards_open) > 0 and on() mapfw_workers_live == 0
        for: 2m
        labels:
          severity: critical
        annotations:
          summary: "mapfw: shards are waiting and no worker is alive"
      - alert: MapfwJobStalled
        # A job with open shards whose shards neither went out (pending) nor came back
        # (completed) for 15 minutes. A shard normally takes seconds to minutes; raise the
        # window for datagen budgets longer than that.
        expr: >
          mapfw:shards_open > 0
          unless on(mapfw_job) (sum by (mapfw_job) (changes(mapfw_shards{state=~"pending|completed"}[15m])) > 0)
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "mapfw: job {{ $labels.mapfw_job }} has leased or completed no shard for 15 minutes"
      - alert: MapfwErrorRate
        # Results refused (malformed or for a lost lease) or leases expiring (workers dying)
        # for more than a tenth of the results received.
        expr: >
          (sum(rate(mapfw_shard_completions_total{outcome=~"rejected|truncated"}[10m])) + sum(rate(mapfw_leases_expired_total[10m])))
          > 0.1 * sum(rate(mapfw_shard_completions_total[10m]))
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "mapfw: more than 10% of shard results are refused or their leases expire"
      - alert: MapfwUnauthenticatedCalls
        expr: sum(rate(mapfw_rpc_unauthenticated_total[5m])) > 1
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "mapfw: more than one call a second is refused for a missing or wrong token"
