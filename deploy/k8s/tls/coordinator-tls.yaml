# JSON patch (RFC 6902) of the coordinator: TLS flags, the Secret mounted,
# the probes verifying the certificate.
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "--tls-cert"
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "/run/secrets/mapfw-tls/tls.crt"
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "--tls-key"
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "/run/secrets/mapfw-tls/tls.key"
- op: add
  path: /spec/template/spec/containers/0/volumeMounts/-
  value: {name: tls, mountPath: /run/secrets/mapfw-tls, readOnly: true}
- op: add
  path: /spec/template/spec/volumes/-
  value: {name: tls, secret: {secretName: mapfw-tls, defaultMode: 288}}   # 0440
- op: add
  path: /spec/template/spec/containers/0/startupProbe/exec/command/-
  value: "--tls-ca=/run/secrets/mapfw-tls/ca.crt"
- op: add
  path: /spec/template/spec/containers/0/readinessProbe/exec/command/-
  value: "--tls-ca=/run/secrets/mapfw-tls/ca.crt"
- op: add
  path: /spec/template/spec/containers/0/livenessProbe/exec/command/-
  value: "--tls-ca=/run/secrets/mapfw-tls/ca.crt"
