#!/usr/bin/env bash
# The README's two commands, exactly as written, in a Debian 12 root that has never seen the
# project: what a new user's first machine has (apt, git, ca-certificates) and nothing else.
#
#   scripts/fresh_root.sh [COMMIT]      (as root; COMMIT defaults to HEAD)
#
# It builds the root with mmdebstrap (installed when missing), clones COMMIT into it, and
# runs each line of the README's first code block there under chroot, printing each one's wall
# time. Uncommitted changes are not part of the test: commit first. A developer runs it by hand
# before a change that touches dependencies; CI runs it on every submission. Without the
# privileges it needs it fails: it never skips.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
commit=$(git rev-parse --verify "${1:-HEAD}^{commit}")

if [ "$(id -u)" -ne 0 ]; then
  echo "fresh-root: needs root (mmdebstrap, mount, chroot); run it as root" >&2
  exit 1
fi
PKGS=(mmdebstrap)
source scripts/lib/packages.sh
install_missing "${PKGS[@]}"

# The README's two commands: the lines of its first fenced code block.
mapfile -t commands < <(awk '/^```/ { if (open) exit; open = 1; next } open && NF' README.md)
if [ ${#commands[@]} -ne 2 ]; then
  echo "fresh-root: README.md's first code block should hold two commands, it holds ${#commands[@]}" >&2
  exit 1
fi

root=$(mktemp -d /var/tmp/baleka-fresh-root.XXXXXX)
mounts_under() { findmnt -R -n -l -o TARGET 2>/dev/null | awk -v r="$root" 'index($0, r "/") == 1'; }
cleanup() {
  local status=$? m
  # Deepest first. /dev is a recursive bind: deleting the root with it still mounted would
  # delete the host's /dev; the disk-full test also mounts a tmpfs inside.
  for pass in 1 2 3; do
    while read -r m; do
      [ -n "$m" ] && { umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true; }
    done < <(mounts_under | sort -r)
    [ -z "$(mounts_under)" ] && break
    sleep 1
  done
  if [ -n "$(mounts_under)" ]; then
    echo "fresh-root: still mounted under $root, not deleting it:" >&2
    mounts_under >&2
    exit 1
  fi
  rm -rf --one-file-system "$root"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

elapsed() { echo "fresh-root: $1: $(($(date +%s) - $2)) s"; }

t0=$(date +%s)
mmdebstrap --variant=apt --include=git,ca-certificates bookworm "$root" </dev/null
elapsed "mmdebstrap bookworm" "$t0"

t0=$(date +%s)
git clone -q --no-hardlinks "$repo" "$root/root/baleka"
git -C "$root/root/baleka" checkout -q "$commit"
elapsed "clone of $commit" "$t0"

mount -t proc proc "$root/proc"
mount --rbind /dev "$root/dev"
mount --make-rslave "$root/dev"
cp /etc/resolv.conf "$root/etc/resolv.conf"

total=$(date +%s)
for c in "${commands[@]}"; do
  echo "fresh-root: running '$c' in the fresh root"
  t0=$(date +%s)
  env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 \
    TERM=dumb chroot "$root" /bin/bash -c "cd /root/baleka && $c" </dev/null
  elapsed "$c" "$t0"
done
elapsed "the README's two commands" "$total"
