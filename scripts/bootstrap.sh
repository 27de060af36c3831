#!/usr/bin/env bash
# Bootstrap everything the build and the tests need. Idempotent: each step checks first.
#   1. Debian packages (installed when run as root, otherwise the apt-get line is printed)
#   2. the project virtual environment .venv from requirements.txt (pinned)
#   3. Unity 2.4.3 (test framework), from Debian's cJSON 1.7.15 source package, verified
#      by SHA-256; skipped when UNITY_DIR points at a Unity checkout of your own.
# Nothing fetched is committed: it all lands in .venv/ and build/third_party/.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf 'bootstrap: %s\n' "$*"; }
die() { printf 'bootstrap: error: %s\n' "$*" >&2; exit 1; }

PYTHON=${PYTHON:-python3.11}
THIRD_PARTY=build/third_party

# ---- 1. Debian packages ------------------------------------------------------------
need_pkgs=(gcc make binutils libglib2.0-0 ca-certificates valgrind iproute2 util-linux libsundials-dev)
command -v "$PYTHON" >/dev/null 2>&1 || need_pkgs+=(python3.11)
if command -v "$PYTHON" >/dev/null 2>&1 && ! "$PYTHON" -c 'import venv, ensurepip' 2>/dev/null; then
    need_pkgs+=(python3.11-venv)
fi
missing=()
for p in "${need_pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# A Python from elsewhere (e.g. a version manager) is fine: do not ask for Debian's.
if [ ${#missing[@]} -gt 0 ]; then
    filtered=()
    for p in "${missing[@]}"; do
        case "$p" in
            python3.11) command -v "$PYTHON" >/dev/null 2>&1 || filtered+=("$p") ;;
            gcc|make) command -v "$p" >/dev/null 2>&1 || filtered+=("$p") ;;
            *) filtered+=("$p") ;;
        esac
    done
    missing=("${filtered[@]+"${filtered[@]}"}")
fi
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -eq 0 ]; then
        say "installing Debian packages: ${missing[*]}"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
    else
        die "missing Debian packages; run: sudo apt-get install -y ${missing[*]}"
    fi
fi
# Onboard targets and bug hunting (make cross, cross-test, pil, lint, fuzz): optional for a user,
# always in CI.
cross_pkgs=(gcc-arm-none-eabi libnewlib-arm-none-eabi gcc-riscv64-unknown-elf gcc-powerpc-linux-gnu
            libc6-dev-powerpc-cross gcc-arm-linux-gnueabihf libc6-dev-armhf-cross qemu-user qemu-system-arm
            cppcheck clang-tidy clang-14 libclang-rt-14-dev)
cross_missing=()
for p in "${cross_pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || cross_missing+=("$p")
done
if [ ${#cross_missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -eq 0 ]; then
        say "installing the cross toolchains: ${cross_missing[*]}"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${cross_missing[@]}" >/dev/null
    else
        say "optional, for make cross / cross-test / lint: sudo apt-get install -y ${cross_missing[*]}"
    fi
fi
command -v "$PYTHON" >/dev/null 2>&1 || die "$PYTHON not found (Python 3.11 is required)"
"$PYTHON" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)' ||
    die "$PYTHON is not Python 3.11"

# ---- 2. virtual environment ---------------------------------------------------------
req_hash=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat .venv/.requirements.sha256 2>/dev/null)" != "$req_hash" ]; then
    say "creating .venv from requirements.txt"
    "$PYTHON" -m venv .venv
    .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
    echo "$req_hash" > .venv/.requirements.sha256
fi
# The project's own Python packages (sil, tools, gsscommon), editable: no path manipulation.
# pyproject.toml; the venv's own setuptools builds it (nothing fetched).
if ! (root=$(pwd) && cd / && "$root/.venv/bin/python" -c 'import gsscommon, sil, tools' 2>/dev/null); then
    say "installing the project's Python packages into .venv (editable)"
    .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
fi

# ---- 3. Unity ------------------------------------------------------------------------
# SHA-256 of the upstream tarball that Debian ships as cjson_1.7.15.orig.tar.gz, and of the
# Unity files the build uses from it (tests/unity/ inside cJSON 1.7.15 is Unity 2.4.3).
ORIG=cjson_1.7.15.orig.tar.gz
ORIG_SHA256=5308fd4bd90cef7aa060558514de6a1a4a0819974a26e6ed13973c5f624c24b2
UNITY_FILES_SHA256="a89aaeeaebb8a9f8b9379493592c1a8a135ece211d48128752d2c4c49724690a  src/unity.c
2d356dcffe0f8d887ece0ad8d5cd0d388aeef5482800a7b8fea6d415be8bcf1f  src/unity.h
874c2af0bcebead08d0f609f77e2306a735ba55205b7776d937120cb616d4304  src/unity_internals.h
c3d7d8f48c9dfb38a4cbaabc2d30a0a5335d2bdd8b454fd70326876e90133299  examples/unity_config.h"
UNITY_DEFAULT=$THIRD_PARTY/cJSON-1.7.15/tests/unity

if [ -n "${UNITY_DIR:-}" ] && [ "$UNITY_DIR" != "$UNITY_DEFAULT" ]; then
    [ -f "$UNITY_DIR/src/unity.c" ] || die "UNITY_DIR=$UNITY_DIR has no src/unity.c"
    say "using Unity from UNITY_DIR=$UNITY_DIR"
elif ! (cd "$UNITY_DEFAULT" 2>/dev/null && echo "$UNITY_FILES_SHA256" | sha256sum --quiet -c - 2>/dev/null); then
    mkdir -p "$THIRD_PARTY"
    if [ ! -f "$THIRD_PARTY/$ORIG" ] || ! echo "$ORIG_SHA256  $THIRD_PARTY/$ORIG" | sha256sum --quiet -c - 2>/dev/null; then
        has_src() { grep -rqsE '^(Types:.*deb-src|deb-src )' /etc/apt/sources.list /etc/apt/sources.list.d/; }
        if ! has_src; then
            [ "$(id -u)" -eq 0 ] || die "no deb-src entries for apt; add them (or set UNITY_DIR to a Unity checkout)"
            say "adding deb-src entries that mirror this machine's deb entries"
            out=/etc/apt/sources.list.d/gss-deb-src.sources
            : > "$out.tmp"
            for f in /etc/apt/sources.list.d/*.sources; do
                [ -f "$f" ] && [ "$f" != "$out" ] || continue
                # Keep the stanzas whose Types include deb, as deb-src stanzas.
                awk 'BEGIN{RS=""; ORS="\n\n"} /(^|\n)Types:[^\n]*(^|[ \t])deb([ \t]|\n|$)/ {
                        sub(/Types:[^\n]*/, "Types: deb-src"); print }' "$f" >> "$out.tmp"
            done
            if [ -f /etc/apt/sources.list ]; then
                grep -E '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' > /etc/apt/sources.list.d/gss-deb-src.list || true
            fi
            mv "$out.tmp" "$out"
            apt-get update -qq
        fi
        say "fetching the cJSON 1.7.15 source package (carries Unity 2.4.3)"
        tmp=$(mktemp -d)
        chmod 755 "$tmp"
        (cd "$tmp" && apt-get source --download-only -qq cjson >/dev/null 2>"$tmp/err") ||
            { cat "$tmp/err" >&2; die "apt-get source cjson failed (or set UNITY_DIR to a Unity checkout)"; }
        [ -f "$tmp/$ORIG" ] || die "apt-get source cjson did not deliver $ORIG"
        mv "$tmp/$ORIG" "$THIRD_PARTY/$ORIG"
        rm -rf "$tmp"
        echo "$ORIG_SHA256  $THIRD_PARTY/$ORIG" | sha256sum --quiet -c - ||
            die "$ORIG checksum mismatch"
    fi
    rm -rf "$THIRD_PARTY/cJSON-1.7.15"
    tar -xzf "$THIRD_PARTY/$ORIG" -C "$THIRD_PARTY" \
        cJSON-1.7.15/tests/unity/src cJSON-1.7.15/tests/unity/examples/unity_config.h
    (cd "$UNITY_DEFAULT" && echo "$UNITY_FILES_SHA256" | sha256sum --quiet -c -) ||
        die "Unity file checksums do not match"
    say "Unity 2.4.3 ready in $UNITY_DEFAULT"
fi
say "ok"
