# JSON patch (RFC 6902) of the workers: verify the coordinator with ca.crt
# (only that key is mounted: workers never see the private key).
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "--tls-ca"
- op: add
  path: /spec/template/spec/containers/0/args/-
  value: "/run/secrets/mapfw-tls/ca.crt"
- op: add
  path: /spec/template/spec/containers/0/volumeMounts/-
  value: {name: tls, mountPath: /run/secrets/mapfw-tls, readOnly: true}
- op: add
  path: /spec/template/spec/volumes/-
  value: {name: tls, secret: {secretName: mapfw-tls, defaultMode: 288, items: [{key: ca.crt, path: ca.crt}]}}
