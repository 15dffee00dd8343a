# Debian packages for the project's scripts: each script names what it needs
# and installs what is missing (as root, or through sudo), from Debian's
# archive only. Sourced; defines functions only.

# The packages among "$@" that are not installed, one per line.
missing_packages() {
    local p
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
    done
}

# require_packages WHO [--no-install-recommends] PACKAGE...
# Installs the missing ones, saying so on stderr as WHO; with everything
# installed it only asks dpkg.
require_packages() {
    local who="$1"
    shift
    local options=()
    if [ "${1:-}" = "--no-install-recommends" ]; then
        options+=("$1")
        shift
    fi
    local missing=()
    mapfile -t missing < <(missing_packages "$@")
    [ ${#missing[@]} -gt 0 ] || return 0
    echo "$who: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${options[@]}" "${missing[@]}" >/dev/null
}
