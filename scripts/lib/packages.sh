# Installs the Debian packages named in PKGS that are missing (sourced by the scripts that set
# something up). Hard dependencies only, as a minimal machine would: apt-get runs with
# --no-install-recommends, so every package a build or a test reads must be listed itself
# (scripts/declared_packages.py checks this against the build).
install_missing() {
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing ${missing[*]}"
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}
