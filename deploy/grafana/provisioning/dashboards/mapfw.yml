apiVersion: 1
providers:
  - name: mapfw
    folder: mapfw
    type: file
    disableDeletion: true
    options:
      path: /var/lib/grafana/dashboards
