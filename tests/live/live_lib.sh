# Shared by the live tests that run real processes (sourced after the distributed tests' lib.sh).
#   need_node_packages FOLDER PACKAGE...   exit 77 (skipped) unless node and each npm package of
#                                          FOLDER's node_modules are there (scripts/setup.sh)
#   live_port LOG                          waits for exo-monitor's "live view on" line in LOG and
#                                          prints the port it bound
need_node_packages() {
  local folder=$1 package
  shift
  if ! command -v node > /dev/null; then echo "SKIP: node is needed (scripts/setup.sh installs it)"; exit 77; fi
  for package in "$@"; do
    if [ ! -f "$folder/node_modules/$package/package.json" ]; then
      echo "SKIP: $package is not installed in $folder (scripts/setup.sh runs npm ci there)"
      exit 77
    fi
  done
}

live_port() {
  wait_for_line "$1" "live view on http://" 20
  sed -n 's|.*live view on http://[^ ]*:\([0-9]*\)/.*|\1|p' "$1" | head -1
}
