#!/bin/sh
# The image's entrypoint: runs `mapfw "$@"` as the unprivileged user mapfw (uid 10001).
#
# Started as root (docker compose), it first copies each file of /run/secrets into /run/mapfw,
# owned by mapfw with mode 0400: compose's file secrets are bind mounts that keep the host
# file's owner and mode, so a token kept at 0600 on the host (as it should be) is unreadable
# for uid 10001 where it is mounted. Commands name the copies (--token-file
# /run/mapfw/mapfw_token). Then it drops to mapfw; /data (the coordinator's volume) is made
# the user's on the way, as a named volume created by an older image may be root's.
#
# Started as any other user (Kubernetes' runAsUser: 10001, the secret mounted group-readable
# through fsGroup), it runs mapfw directly and copies nothing.
set -eu
if [ "$(id -u)" = 0 ]; then
  # /run/mapfw: a tmpfs in docker-compose.yml (root's, as the engine mounts it), else the image's folder.
  mkdir -p /run/mapfw
  chown mapfw:mapfw /run/mapfw
  chmod 0700 /run/mapfw
  if [ -d /run/secrets ]; then
    for f in /run/secrets/*; do
      [ -f "$f" ] || continue
      install -o mapfw -g mapfw -m 0400 "$f" "/run/mapfw/$(basename "$f")"
    done
  fi
  chown mapfw:mapfw /data
  exec setpriv --reuid=mapfw --regid=mapfw --init-groups --inh-caps=-all -- /usr/local/bin/mapfw "$@"
fi
exec /usr/local/bin/mapfw "$@"
