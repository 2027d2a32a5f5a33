#!/usr/bin/env bash
# test_deb.sh BUILD_DIR WORK_DIR VERSION: build the .deb, unpack it, run what it installed.
set -euo pipefail
build="$1"; work="$2"; version="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "packaging test: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work/out" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack failed"; }
deb=$(ls "$work"/out/actuate_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || fail "no .deb in $work/out"
echo "package: $deb ($(du -h "$deb" | cut -f1))"

dpkg-deb -c "$deb" > "$work/contents.txt"
for f in ./usr/bin/actuate-cli ./usr/bin/actuate ./usr/share/applications/actuate.desktop \
         ./usr/share/icons/hicolor/scalable/apps/actuate.svg ./usr/share/mime/packages/actuate.xml; do
  grep -q " $f\$" "$work/contents.txt" || fail "the package lacks $f"
done

depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
[ -n "$depends" ] || fail "no Depends field"
case "$depends" in *-dev*) fail "depends on a -dev package: $depends" ;; esac
for lib in libqt5widgets5 libqt5svg5 libqt5multimedia5-plugins libvtk9.1 libpcl-io1.13 libassimp5 libsndfile1; do
  case "$depends" in *"$lib"*) ;; *) fail "Depends lacks $lib" ;; esac
done
# The Multimedia library itself (shlibdeps), not only its plugins (our own entry), which the
# pattern above would also match.
echo "$depends" | grep -Eq '(^|, )libqt5multimedia5( |,|$)' || fail "Depends lacks libqt5multimedia5"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "version is not $version"

root="$work/root"
dpkg -x "$deb" "$root"
out=$("$root/usr/bin/actuate-cli" --version)
[ "$out" = "actuate-cli $version" ] || fail "actuate-cli --version printed '$out'"
grep -q "^MimeType=application/x-actuate-project;" "$root/usr/share/applications/actuate.desktop" \
  || fail "the desktop entry does not claim the project MIME type"
grep -q 'glob pattern="\*.actuate.json"' "$root/usr/share/mime/packages/actuate.xml" \
  || fail "the MIME type does not match *.actuate.json"
# Stripped: the installed executables carry no debug sections.
if readelf -S "$root/usr/bin/actuate-cli" | grep -q debug_info; then fail "actuate-cli is not stripped"; fi
echo "packaging test: ok ($out)"
