#!/usr/bin/env bash
# Self-test of the browser scripts (validate_gltf.mjs, check_report.mjs) on fixtures from make_fixture.mjs:
# the good cases must pass and each broken page must fail for its own reason. Also checks that the
# committed templates/report/viewer.bundle.js is what `npm run build-viewer` makes from viewer.js.
# Needs node_modules (scripts/setup.sh) and /usr/bin/chromium. Exits 1 if any expectation is wrong.
set -euo pipefail

log() { printf 'selftest: %s\n' "$*"; }

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
HERE="$ROOT/tests/browser"
WORK="$(mktemp -d -t snakec-browser-selftest.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
cd "$ROOT"

wrong=()

# expect NAME WANT_RC WANT_SUBSTRING COMMAND...: runs COMMAND, compares its exit code and looks for the substring in its stdout.
expect() {
    local name="$1" want_rc="$2" want_text="$3"; shift 3
    local out rc=0
    out="$("$@" 2>"$WORK/$name.stderr")" || rc=$?
    printf '%s\n' "$out" >"$WORK/$name.out"
    if [ "$rc" != "$want_rc" ]; then
        wrong+=("$name: exit code $rc, expected $want_rc")
        printf '%s\n' "$out" | head -c 2000 >&2; echo >&2
        tail -n 5 "$WORK/$name.stderr" >&2
    elif ! grep -qF -- "$want_text" <<<"$out"; then
        wrong+=("$name: output lacks '$want_text'")
        printf '%s\n' "$out" | head -c 2000 >&2; echo >&2
    else
        log "ok   $name"
    fi
}

# --- The bundle is up to date -----------------------------------------------------------
# The same esbuild command as `npm run build-viewer`, written elsewhere, must give the same bytes.
BUILD_CMD="$(node -e 'console.log(JSON.parse(require("fs").readFileSync("package.json","utf8")).scripts["build-viewer"])')"
fresh_cmd="${BUILD_CMD/--outfile=templates\/report\/viewer.bundle.js/--outfile=$WORK/viewer.bundle.js}"
if [ "$fresh_cmd" = "$BUILD_CMD" ]; then
    wrong+=("bundle: cannot find --outfile in the build-viewer script")
elif ! (PATH="$ROOT/node_modules/.bin:$PATH" bash -c "$fresh_cmd --log-level=warning"); then
    wrong+=("bundle: esbuild failed")
elif ! cmp -s "$WORK/viewer.bundle.js" templates/report/viewer.bundle.js; then
    wrong+=("bundle: templates/report/viewer.bundle.js is stale; run npm run build-viewer and commit it")
else
    log "ok   bundle is up to date"
fi

# --- Fixtures ---------------------------------------------------------------------------
VARIANTS=(ok static external outside-file console-error missing-section bad-glb)
for v in "${VARIANTS[@]}"; do
    node "$HERE/make_fixture.mjs" "$WORK/$v" "$v" >/dev/null
done
printf 'not a glb' >"$WORK/broken.glb"

# --- validate_gltf.mjs ------------------------------------------------------------------
expect validate-ok     0 '"errors":0,"warnings":0' node "$HERE/validate_gltf.mjs" "$WORK/ok/robot.glb" "$WORK/static/robot.glb"
expect validate-broken 1 '"errors":1'              node "$HERE/validate_gltf.mjs" "$WORK/ok/robot.glb" "$WORK/broken.glb"
expect validate-usage  2 ''                        node "$HERE/validate_gltf.mjs"

# --- check_report.mjs: each variant's exit code and the reason it must give ---------------
expect report-ok              0 '"checked":true'                     node "$HERE/check_report.mjs" "$WORK/ok/report.html" "$WORK/ok.png"
expect report-static          0 '"reason":"the glb has no animation clips"' node "$HERE/check_report.mjs" "$WORK/static/report.html" "$WORK/static.png"
expect report-external        1 'https://example.com/x.png'          node "$HERE/check_report.mjs" "$WORK/external/report.html" "$WORK/external.png"
expect report-outside-file    1 'file:///etc/hostname'               node "$HERE/check_report.mjs" "$WORK/outside-file/report.html" "$WORK/outside-file.png"
expect report-console-error   1 'fixture: a deliberate console error' node "$HERE/check_report.mjs" "$WORK/console-error/report.html" "$WORK/console-error.png"
expect report-missing-section 1 'missing sections: firmware'         node "$HERE/check_report.mjs" "$WORK/missing-section/report.html" "$WORK/missing-section.png"
expect report-bad-glb         1 'viewer error: '                     node "$HERE/check_report.mjs" "$WORK/bad-glb/report.html" "$WORK/bad-glb.png"
for shot in ok static; do
    [ -s "$WORK/$shot.png" ] || wrong+=("report-$shot: no screenshot written")
done

if [ "${#wrong[@]}" -gt 0 ]; then
    echo "selftest: FAILED:" >&2
    printf 'selftest:   - %s\n' "${wrong[@]}" >&2
    exit 1
fi
log "all expectations met"
