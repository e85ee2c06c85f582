#!/usr/bin/env bash
# The Debian package as a new host gets it: `cpack -G DEB` makes exo_<version>_amd64.deb; its
# dependencies (read by dpkg-shlibdeps from the programs) are packages this host has; unpacked into
# an empty root, the installed programs run from it alone: they read the installed QoS profiles
# (proved by breaking that copy: each installed process then names it and exits 7), and the installed
# launch file runs the installed processes in lockstep, byte for byte equal to the installed exo-sim.
# Usage: package_test.sh <build-dir> <bin-dir> <source-dir> <domain-offset>
BUILD=$1 BIN=$2 SRC=$3
source "$SRC/tests/integration/distributed/lib.sh"
claim_domain "$4"
unset EXO_QOS_FILE EXO_DOMAIN_ID

version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$BUILD/CPackConfig.cmake")
[ -n "$version" ] || fail "no CPACK_PACKAGE_VERSION in $BUILD/CPackConfig.cmake"
cpack --config "$BUILD/CPackConfig.cmake" -G DEB -B "$WORK/pkg" > "$WORK/cpack.log" 2>&1 || fail "cpack: $(tail -5 "$WORK/cpack.log")"
deb="$WORK/pkg/exo_${version}_amd64.deb"
[ -s "$deb" ] || fail "no $deb: $(ls "$WORK/pkg")"
log "package: $(basename "$deb"), $(stat -c %s "$deb") bytes"

dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./||' > "$WORK/contents.txt"
for f in usr/bin/exo-sim usr/bin/exo-plant usr/bin/exo-observer usr/bin/exo-controller usr/bin/exo-monitor \
         usr/bin/exo-launch usr/bin/exo-estop usr/bin/exo-doctor usr/bin/exo-security usr/share/exo/qos_profiles.xml usr/share/exo/exo.idl \
         usr/share/exo/scenarios/nominal.yaml usr/share/exo/launch/local.yaml usr/share/doc/exo/README.md \
         usr/share/doc/exo/safety.md usr/share/doc/exo/recording.md usr/share/doc/exo/images/dashboard.png \
         usr/share/exo/layouts/exo-foxglove-layout.json usr/share/exo/dashboard/index.html; do
  grep -qx "$f" "$WORK/contents.txt" || fail "the package has no $f"
done
for f in "$SRC"/scenarios/*.yaml; do
  grep -qx "usr/share/exo/scenarios/$(basename "$f")" "$WORK/contents.txt" || fail "the package lacks scenario $(basename "$f")"
done
! grep -q "$SRC\|$BUILD" "$WORK/contents.txt" || fail "the package holds a path of this build"

depends=$(dpkg-deb -f "$deb" Depends)
log "Depends: $depends"
[ -n "$depends" ] || fail "the package declares no dependencies"
for dep in $(echo "$depends" | tr ',' '\n' | sed 's/(.*)//; s/|.*//' | tr -d ' '); do
  dpkg-query -W -f='${Status}' "$dep" 2> /dev/null | grep -q "install ok installed" ||
    fail "dependency $dep is not a package installed here"
done
grep -q "libfastrtps" <<< "$depends" || fail "Fast DDS is not among the dependencies"

root="$WORK/root"
dpkg-deb -x "$deb" "$root"
ibin="$root/usr/bin" ishare="$root/usr/share/exo"
"$ibin/exo-sim" "$ishare/scenarios/nominal.yaml" --print-scenario --duration 2 > "$WORK/short.yaml" ||
  fail "the installed exo-sim cannot read the installed nominal scenario"

# The installed programs read the installed profiles: broken, the plant names that copy.
cp "$ishare/qos_profiles.xml" "$WORK/qos.good"
echo "<not-xml" > "$ishare/qos_profiles.xml"
for p in plant observer controller monitor; do
  "$ibin/exo-$p" "$WORK/short.yaml" --domain "$d" --mode lockstep > "$WORK/broken-$p.log" 2>&1 &
  PID[broken-$p]=$!
  wait_exit "broken-$p" 20
  grep -h "qos_file" "$WORK/broken-$p.log" | head -1
  # 7: a DDS endpoint that cannot be created (docs/safety.md, exit codes)
  [ "${RC[broken-$p]}" -eq 7 ] || fail "the installed $p with a broken installed QoS file exited ${RC[broken-$p]}, expected 7"
  grep -q "$ishare/qos_profiles.xml" "$WORK/broken-$p.log" || fail "the installed $p did not name the installed QoS file"
done
cp "$WORK/qos.good" "$ishare/qos_profiles.xml"

"$ibin/exo-sim" "$WORK/short.yaml" -o "$WORK/sim" -q > "$WORK/sim.log" 2>&1 || fail "installed exo-sim failed"
"$ibin/exo-launch" "$ishare/launch/local.yaml" --set scenario="$WORK/short.yaml" --set mode=lockstep \
  --set domain_id="$d" --set run_folder="$WORK/run" --set live=127.0.0.1:0 > "$WORK/launch.log" 2>&1 &
PID[launch]=$!
wait_exit launch 120
[ "${RC[launch]}" -eq 0 ] || fail "installed exo-launch exited ${RC[launch]}: $(tail -5 "$WORK/launch.log")"
grep -h "exo-monitor: .*samples logged" "$WORK/launch.log"
same_as_sim "$WORK/sim" "$WORK/run"
# The installed monitor serves the installed dashboard (share/exo/dashboard beside its bin folder).
grep -q "live view on http://127.0.0.1:" "$WORK/launch.log" || fail "the installed monitor did not start its live view"
! grep -q "no dashboard at" "$WORK/launch.log" || fail "the installed monitor did not find the installed dashboard: $(grep 'no dashboard' "$WORK/launch.log")"
[ -s "$WORK/run/run.mcap" ] || fail "the installed monitor wrote no run.mcap"
check_shm 1  # exo-launch removes what its processes leave
echo "package: $(basename "$deb") installs a working system (lockstep equal to exo-sim)"
